//! The direction-sampling techniques shared by the direct integrator's
//! direction strategies and the path tracer's bounces: each samples a local
//! direction and knows its own density, which MIS needs.

use glam::{Vec2, Vec3};
use sampling::Frame;
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use crate::material::Material;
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
    /// The outgoing direction, local.
    pub wo: Vec3,
}

impl<'a> Shading<'a> {
    /// The shading context at `hit` for light leaving towards `wo_world`.
    pub fn new(material: &'a Material, hit: &SurfaceHit, wo_world: Vec3) -> Self {
        let frame = Frame::from_z(hit.shading_normal);
        Self {
            material,
            frame,
            wo: frame.to_local(wo_world),
        }
    }

    /// fr |cos θi| for the world direction `wi`, and `wi` in the local frame.
    #[inline]
    pub fn eval(&self, wi: Vec3) -> (Rgb, Vec3) {
        let local = self.frame.to_local(wi);
        (self.material.eval(self.wo, local) * local.z.abs(), local)
    }
}

impl DirectionSampler {
    /// A local direction and its density, from `u` and, where the material
    /// has a choice of lobes, the number `lobe` returns; hemisphere warps are
    /// mirrored to the side of `wo` (which is where a two-sided material
    /// reflects).
    #[inline]
    pub fn sample(
        self,
        shading: &Shading,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
    ) -> Option<(Vec3, Pdf<SolidAngle>)> {
        let w = match self {
            Self::Bsdf => return shading.material.sample_direction(shading.wo, lobe, u),
            Self::UniformHemisphere => warp::sample_uniform_hemisphere(u),
            Self::ThetaPhi => warp::sample_theta_phi(u),
            Self::Cosine => warp::sample_cosine_hemisphere(u),
        };
        let w = if shading.wo.z < 0.0 { flip(w) } else { w };
        let pdf = self.pdf(shading, w);
        pdf.is_positive().then_some((w, pdf))
    }

    /// [`DirectionSampler::sample`] with fr(wo, wi) as well (the material's
    /// own sampling gets it without orienting the directions again).
    #[inline(always)]
    pub fn sample_eval(
        self,
        shading: &Shading,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
    ) -> Option<(Vec3, Pdf<SolidAngle>, Rgb)> {
        if self == Self::Bsdf {
            return shading.material.sample_eval(shading.wo, lobe, u);
        }
        let (w, pdf) = self.sample(shading, lobe, u)?;
        Some((w, pdf, shading.material.eval(shading.wo, w)))
    }

    /// fr(wo, wi) and the density [`DirectionSampler::pdf`] of the local `wi`,
    /// orienting the directions once for the material's own sampling.
    #[inline(always)]
    pub fn eval_pdf(self, shading: &Shading, wi: Vec3) -> (Rgb, Pdf<SolidAngle>) {
        if self == Self::Bsdf {
            return shading.material.eval_pdf(shading.wo, wi);
        }
        (shading.material.eval(shading.wo, wi), self.pdf(shading, wi))
    }

    /// The density with which [`DirectionSampler::sample`] returns the local `wi`.
    /// Always inlined: `#[inline]` alone left it a call in the path tracer's
    /// light sample, around which the shading frame was spilled.
    #[inline(always)]
    pub fn pdf(self, shading: &Shading, wi: Vec3) -> Pdf<SolidAngle> {
        if self == Self::Bsdf {
            return shading.material.pdf(shading.wo, wi);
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
