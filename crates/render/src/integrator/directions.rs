//! The direction-sampling techniques shared by the direct integrator's
//! direction strategies and the path tracer's bounces: each samples a local
//! direction and knows its own density, which MIS needs.

use glam::{Vec2, Vec3};
use sampling::Frame;
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use crate::bsdf::{Material, Scattered};
use crate::scene::Rgb;
use crate::world::SurfaceHit;

/// How a direction leaving a surface is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectionSampler {
    /// Uniform on the hemisphere, pdf 1/(2π).
    UniformHemisphere,
    /// The regular θ, φ map, pdf 1/(π² sin θ).
    ThetaPhi,
    /// ∝ cos θ.
    Cosine,
    /// The material's own sampling.
    Bsdf,
}

/// The material at a hit in its local shading frame, and the outgoing direction.
pub struct Shading<'a> {
    /// The material.
    pub material: &'a Material,
    /// The shading frame (z = shading normal).
    pub frame: Frame,
    /// The texture coordinates of the hit.
    pub uv: Vec2,
    /// The outgoing direction, local, as far as the material reads it: whole
    /// where the material depends on the azimuth, else its z alone (x = y = 0;
    /// see [`Material::depends_on_azimuth`]).
    pub wo: Vec3,
}

impl<'a> Shading<'a> {
    /// The shading context at `hit` for light leaving towards `wo_world`.
    pub fn new(material: &'a Material, hit: &SurfaceHit, wo_world: Vec3) -> Self {
        let frame = Frame::from_z(hit.shading_normal);
        Self {
            material,
            frame,
            uv: hit.uv,
            wo: local(&frame, wo_world, material.depends_on_azimuth()),
        }
    }

    /// fr |cos θi| for the world direction `wi`, and `wi` in the local frame
    /// as far as the material reads it (as [`Shading::wo`]).
    #[inline]
    pub fn eval(&self, wi: Vec3) -> (Rgb, Vec3) {
        let local = local(&self.frame, wi, self.material.depends_on_azimuth());
        (
            self.material.eval(self.wo, local, self.uv) * local.z.abs(),
            local,
        )
    }

    /// fr |cos θi| for the world direction `wi` and the density with which
    /// `sampler` draws it, computing only the local coordinates that they read.
    #[inline(always)]
    pub fn eval_pdf(&self, sampler: DirectionSampler, wi: Vec3) -> (Rgb, Pdf<SolidAngle>) {
        let whole = self.material.depends_on_azimuth() || sampler == DirectionSampler::ThetaPhi;
        let local = local(&self.frame, wi, whole);
        let (f, pdf) = sampler.eval_pdf(self, local);
        (f * local.z.abs(), pdf)
    }
}

/// `v` in `frame`: whole where `whole`, else its z alone, `v · n` (the last
/// of [`Frame::to_local`]'s dot products, so the same bits), for readers of
/// cos θ alone: the x and y would be computed for nothing.
#[inline(always)]
fn local(frame: &Frame, v: Vec3, whole: bool) -> Vec3 {
    if whole {
        frame.to_local(v)
    } else {
        Vec3::new(0.0, 0.0, v.dot(frame.n))
    }
}

impl DirectionSampler {
    /// A local direction from `u` and, where the material has a choice of
    /// lobes, the number `lobe` returns, with its density and fr there (the
    /// material's own sampling may draw a delta lobe, with its weight);
    /// hemisphere warps are mirrored to the side of `wo` (which is where a
    /// two-sided material reflects) and see the continuous lobes only.
    #[inline(always)]
    pub fn sample_eval(
        self,
        shading: &Shading,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
    ) -> Option<Scattered> {
        if self == Self::Bsdf {
            return shading
                .material
                .sample_eval(shading.wo, lobe, u, shading.uv);
        }
        let (wi, pdf) = self.sample_warp(shading, u)?;
        Some(Scattered::Continuous {
            wi,
            pdf,
            f: shading.material.eval(shading.wo, wi, shading.uv),
        })
    }

    /// A local direction of a hemisphere warp from `u`, mirrored to the side
    /// of `wo`, with its density (`None` where it is 0, and for
    /// [`DirectionSampler::Bsdf`], whose directions are the material's).
    #[inline(always)]
    pub fn sample_warp(self, shading: &Shading, u: Vec2) -> Option<(Vec3, Pdf<SolidAngle>)> {
        let w = match self {
            Self::Bsdf => return None,
            Self::UniformHemisphere => warp::sample_uniform_hemisphere(u),
            Self::ThetaPhi => warp::sample_theta_phi(u),
            Self::Cosine => warp::sample_cosine_hemisphere(u),
        };
        let wi = if shading.wo.z < 0.0 { flip(w) } else { w };
        let pdf = self.pdf(shading, wi);
        pdf.is_positive().then_some((wi, pdf))
    }

    /// fr(wo, wi) and the density [`DirectionSampler::pdf`] of the local `wi`,
    /// orienting the directions once for the material's own sampling.
    #[inline(always)]
    pub fn eval_pdf(self, shading: &Shading, wi: Vec3) -> (Rgb, Pdf<SolidAngle>) {
        if self == Self::Bsdf {
            return shading.material.eval_pdf(shading.wo, wi, shading.uv);
        }
        (
            shading.material.eval(shading.wo, wi, shading.uv),
            self.pdf(shading, wi),
        )
    }

    /// The density with which [`DirectionSampler::sample`] returns the local `wi`.
    /// Always inlined: `#[inline]` alone left it a call in the path tracer's
    /// light sample, around which the shading frame was spilled.
    #[inline(always)]
    pub fn pdf(self, shading: &Shading, wi: Vec3) -> Pdf<SolidAngle> {
        if self == Self::Bsdf {
            return shading.material.pdf(shading.wo, wi, shading.uv);
        }
        // Hemisphere warps live on the side of wo.
        let w = if shading.wo.z < 0.0 { flip(wi) } else { wi };
        match self {
            Self::UniformHemisphere => warp::uniform_hemisphere_pdf(w),
            Self::ThetaPhi => warp::theta_phi_pdf(w),
            Self::Cosine => warp::cosine_hemisphere_pdf(w),
            Self::Bsdf => unreachable!("handled above"),
        }
    }
}

#[inline]
fn flip(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

#[cfg(test)]
mod tests {
    use sampling::rng::SampleStream;

    use super::*;
    use crate::bsdf::{Bsdf, Diffuse, Phong, Sides};

    /// A unit vector from two uniform numbers (uniform on the sphere).
    fn unit(u: Vec2) -> Vec3 {
        let z = 1.0 - 2.0 * u.x;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let (s, c) = (std::f32::consts::TAU * u.y).sin_cos();
        Vec3::new(r * c, r * s, z)
    }

    /// Shading with the partial local directions gives every technique's
    /// samples, values and densities bit for bit as with the whole ones, for
    /// a diffuse and a Phong material, one- and two-sided, `wo` and `wi` on
    /// any side of random frames.
    #[test]
    fn partial_local_directions_change_no_bit() {
        let models = [
            Bsdf::Diffuse(Diffuse::new(Vec3::new(0.2, 0.5, 0.8))),
            Bsdf::Phong(Phong::new(Vec3::splat(0.3), Vec3::splat(0.5), 12.0)),
        ];
        let samplers = [
            DirectionSampler::UniformHemisphere,
            DirectionSampler::ThetaPhi,
            DirectionSampler::Cosine,
            DirectionSampler::Bsdf,
        ];
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        let mut rng = SampleStream::new(21, 0, 0);
        for model in models {
            for sides in [Sides::FrontOnly, Sides::Both] {
                let material = Material::new(model.clone(), sides);
                for _ in 0..4000 {
                    let frame = Frame::from_z(unit(rng.next_2d()));
                    let (wo_world, wi_world) = (unit(rng.next_2d()), unit(rng.next_2d()));
                    let whole = Shading {
                        material: &material,
                        frame,
                        uv: Vec2::ZERO,
                        wo: frame.to_local(wo_world),
                    };
                    let partial = Shading {
                        wo: local(&frame, wo_world, material.depends_on_azimuth()),
                        ..whole
                    };
                    let (u_lobe, u) = (rng.next_f32(), rng.next_2d());
                    for sampler in samplers {
                        let sampled = |shading: &Shading| {
                            sampler.sample_eval(shading, || u_lobe, u).map(|s| match s {
                                Scattered::Continuous { wi, pdf, f } => {
                                    (bits(wi), pdf.value().to_bits(), bits(f))
                                }
                                Scattered::Delta(d) => (bits(d.wi), 0, bits(d.weight)),
                            })
                        };
                        assert_eq!(sampled(&partial), sampled(&whole), "{model:?}, {sampler:?}");
                        let wi = frame.to_local(wi_world);
                        let (f, pdf) = sampler.eval_pdf(&whole, wi);
                        let (f_cos, pdf_partial) = partial.eval_pdf(sampler, wi_world);
                        assert_eq!(
                            (bits(f_cos), pdf_partial.value().to_bits()),
                            (bits(f * wi.z.abs()), pdf.value().to_bits()),
                            "{model:?}, {sampler:?}"
                        );
                        let (f_cos, wi_partial) = partial.eval(wi_world);
                        let f_cos_whole = material.eval(whole.wo, wi, Vec2::ZERO) * wi.z.abs();
                        assert_eq!(bits(f_cos), bits(f_cos_whole), "{model:?}");
                        assert_eq!(
                            material
                                .pdf(partial.wo, wi_partial, Vec2::ZERO)
                                .value()
                                .to_bits(),
                            material.pdf(whole.wo, wi, Vec2::ZERO).value().to_bits(),
                            "{model:?}"
                        );
                    }
                }
            }
        }
    }
}
