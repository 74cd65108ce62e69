//! Materials at render time: evaluation, sampling and pdf of each BSDF
//! (DESIGN.md §1.4), in the local shading frame (z = shading normal,
//! directions pointing away from the surface).
//!
//! One-sided materials are black from the back, as in Mitsuba; a two-sided one
//! mirrors both directions to the front before evaluating.

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use crate::scene::{MaterialDescription, MaterialModel, Rgb};

/// A BSDF sample: direction, its pdf and the weight f·|cos θi| / pdf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Incident direction, local frame.
    pub wi: Vec3,
    /// Density of `wi` (the mixture pdf over all lobes).
    pub pdf: Pdf<SolidAngle>,
    /// f(wo, wi) |cos θi| / pdf — what the estimator multiplies by.
    pub weight: Rgb,
}

/// A material ready for shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// The diffuse lobe's fr, kd / π (the reflectance of a diffuse material,
    /// the `diffuse` of a Phong one), computed once.
    diffuse_fr: Rgb,
    model: MaterialModel,
    two_sided: bool,
    /// Probability of sampling the diffuse lobe of a Phong material.
    diffuse_probability: f32,
}

impl Material {
    /// The render-time form of a described material.
    pub fn new(description: &MaterialDescription) -> Self {
        let diffuse = match description.model {
            MaterialModel::Diffuse { reflectance } => reflectance,
            MaterialModel::Phong { diffuse, .. } => diffuse,
        };
        let diffuse_probability = match description.model {
            MaterialModel::Diffuse { .. } => 1.0,
            // Lobe choice ∝ the lobes' albedos (their mean over channels).
            MaterialModel::Phong {
                diffuse, specular, ..
            } => {
                let (d, s) = (mean(diffuse), mean(specular));
                if d + s > 0.0 { d / (d + s) } else { 1.0 }
            }
        };
        Self {
            diffuse_fr: diffuse * std::f32::consts::FRAC_1_PI,
            model: description.model,
            two_sided: description.two_sided,
            diffuse_probability,
        }
    }

    /// Directions as the front-facing model sees them, or `None` if the
    /// configuration scatters nothing (back of a one-sided material, or the
    /// two directions on opposite sides).
    #[inline]
    fn oriented(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, Vec3)> {
        if wo.z * wi.z <= 0.0 {
            return None;
        }
        if wo.z > 0.0 {
            Some((wo, wi))
        } else if self.two_sided {
            Some((flip(wo), flip(wi)))
        } else {
            None
        }
    }

    /// The BSDF value fr(wo, wi) (without the cosine).
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        self.oriented(wo, wi)
            .map_or(Rgb::ZERO, |(wo, wi)| self.front_eval(wo, wi))
    }

    /// The density with which [`Material::sample`] returns `wi` given `wo`.
    // Always inlined, for the same reason as `sample_direction`.
    #[inline(always)]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> Pdf<SolidAngle> {
        self.oriented(wo, wi)
            .map_or(Pdf::ZERO, |(wo, wi)| self.front_pdf(wo, wi))
    }

    /// [`Material::eval`] and [`Material::pdf`] together, orienting the
    /// directions once (next-event estimation needs both).
    #[inline(always)]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Rgb, Pdf<SolidAngle>) {
        self.oriented(wo, wi)
            .map_or((Rgb::ZERO, Pdf::ZERO), |(wo, wi)| {
                (self.front_eval(wo, wi), self.front_pdf(wo, wi))
            })
    }

    /// fr of front-facing directions (both `z > 0`, as [`Material::oriented`]
    /// returns them). Always inlined: `#[inline]` left it a call in the
    /// path tracer's bounce.
    #[inline(always)]
    fn front_eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        match self.model {
            MaterialModel::Diffuse { .. } => self.diffuse_fr,
            MaterialModel::Phong {
                specular, exponent, ..
            } => {
                let h = (wo + wi).normalize();
                // Normalised Blinn-Phong: ks (m + 8)/(8π) cos^m θh.
                let glossy =
                    (exponent + 8.0) / (8.0 * std::f32::consts::PI) * h.z.max(0.0).powf(exponent);
                self.diffuse_fr + specular * glossy
            }
        }
    }

    /// The sampling density of front-facing directions.
    #[inline(always)]
    fn front_pdf(&self, wo: Vec3, wi: Vec3) -> Pdf<SolidAngle> {
        let diffuse = warp::cosine_hemisphere_pdf(wi);
        match self.model {
            MaterialModel::Diffuse { .. } => diffuse,
            MaterialModel::Phong { exponent, .. } => {
                let p = self.diffuse_probability;
                diffuse * p + warp::blinn_phong_reflection_pdf(wo, wi, exponent) * (1.0 - p)
            }
        }
    }

    /// Sample an incident direction: pick a lobe with `u_lobe`, then warp `u`.
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        let (wi, pdf) = self.sample_direction(wo, || u_lobe, u)?;
        let weight = self.eval(wo, wi) * (wi.z.abs() / pdf.value());
        Some(BsdfSample { wi, pdf, weight })
    }

    /// [`Material::sample`]'s direction and density, without the weight (for
    /// callers that evaluate the BSDF themselves), with the lobe number drawn
    /// by `lobe` only where there is a choice (a Phong material): a diffuse
    /// material needs no number for it.
    // Always inlined: as a call, the path tracer spilled its vertex state
    // around it (every vector register is caller-saved).
    #[inline(always)]
    pub fn sample_direction(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
    ) -> Option<(Vec3, Pdf<SolidAngle>)> {
        let (side, _, front_wi) = self.sample_front(wo, lobe, u)?;
        let wi = z_times(front_wi, side);
        let pdf = self.pdf(wo, wi);
        pdf.is_positive().then_some((wi, pdf))
    }

    /// [`Material::sample_direction`] with fr(wo, wi) as well, both taken on
    /// the front where the sample is drawn: no second orientation.
    #[inline(always)]
    pub fn sample_eval(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
    ) -> Option<(Vec3, Pdf<SolidAngle>, Rgb)> {
        let (side, front_wo, front_wi) = self.sample_front(wo, lobe, u)?;
        // `oriented`'s test (the factors ±1 leave the product's magnitude and
        // sign alone); past it, `oriented` would return these front directions.
        if front_wo.z * front_wi.z <= 0.0 {
            return None;
        }
        let wi = z_times(front_wi, side);
        let pdf = self.front_pdf(front_wo, front_wi);
        let f = self.front_eval(front_wo, front_wi);
        pdf.is_positive().then_some((wi, pdf, f))
    }

    /// The sampling on the front: the side of `wo` as a factor ±1 of z, and
    /// `wo` and the sampled `wi` mirrored to the front by it.
    #[inline(always)]
    fn sample_front(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
    ) -> Option<(f32, Vec3, Vec3)> {
        if wo.z == 0.0 || (wo.z < 0.0 && !self.two_sided) {
            return None;
        }
        // The side as a factor ±1 of z (exact), not a select of vectors.
        let side = if wo.z > 0.0 { 1.0 } else { -1.0 };
        let front_wo = z_times(wo, side);
        let front_wi = match self.model {
            MaterialModel::Phong { exponent, .. } if lobe() >= self.diffuse_probability => {
                warp::sample_blinn_phong_reflection(u, front_wo, exponent)
            }
            _ => warp::sample_cosine_hemisphere(u),
        };
        Some((side, front_wo, front_wi))
    }

    /// Whether fr, the pdf or the sampling read the directions' azimuths
    /// (x and y): a diffuse material reads cos θ alone, so its callers may
    /// leave x and y zero (and skip computing them).
    #[inline]
    pub fn depends_on_azimuth(&self) -> bool {
        matches!(self.model, MaterialModel::Phong { .. })
    }

    /// The directional-hemispherical reflectance of the diffuse part plus the
    /// specular reflectance: what the `albedo` debug integrator shows.
    pub fn albedo(&self) -> Rgb {
        match self.model {
            MaterialModel::Diffuse { reflectance } => reflectance,
            MaterialModel::Phong {
                diffuse, specular, ..
            } => diffuse + specular,
        }
    }

    /// Whether the back face scatters.
    pub fn is_two_sided(&self) -> bool {
        self.two_sided
    }
}

#[inline]
fn flip(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

/// `w` with its z multiplied by `factor`.
#[inline]
fn z_times(w: Vec3, factor: f32) -> Vec3 {
    Vec3::new(w.x, w.y, w.z * factor)
}

#[inline]
fn mean(c: Rgb) -> f32 {
    (c.x + c.y + c.z) / 3.0
}
