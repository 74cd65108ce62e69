//! Mitsuba's `diffuse`: the Lambertian BSDF fr = ρ / π, sampled ∝ cos θ.

use std::f32::consts::FRAC_1_PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use super::{BsdfFlags, BsdfModel, Sampled};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A Lambertian reflector.
#[derive(Clone, Debug, PartialEq)]
pub struct Diffuse {
    /// The reflectance ρ per channel, in [0, 1] (Mitsuba's default 0.5).
    pub reflectance: Texture<Rgb>,
}

impl fmt::Display for Diffuse {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "diffuse, reflectance {}", self.reflectance)
    }
}

impl Diffuse {
    /// A Lambertian reflector of reflectance `reflectance`.
    pub fn new(reflectance: impl Into<Texture<Rgb>>) -> Self {
        Self {
            reflectance: reflectance.into(),
        }
    }
}

impl BsdfModel for Diffuse {
    const NAME: &'static str = "diffuse";

    /// fr = ρ / π.
    #[inline(always)]
    fn eval(&self, _wo: Vec3, _wi: Vec3, uv: Vec2) -> Rgb {
        self.reflectance.eval(uv) * FRAC_1_PI
    }

    /// cos θi / π.
    #[inline(always)]
    fn pdf(&self, _wo: Vec3, wi: Vec3, _uv: Vec2) -> Pdf<SolidAngle> {
        warp::cosine_hemisphere_pdf(wi)
    }

    /// A direction ∝ cos θ.
    #[inline(always)]
    fn sample(
        &self,
        _wo: Vec3,
        _lobe: impl FnOnce() -> f32,
        u: Vec2,
        _uv: Vec2,
    ) -> Option<Sampled> {
        Some(Sampled::Continuous(warp::sample_cosine_hemisphere(u)))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::DIFFUSE_REFLECTION
    }

    /// The reflectance.
    fn albedo(&self, uv: Vec2) -> Rgb {
        self.reflectance.eval(uv)
    }

    /// The reflectance lies in [0, 1].
    fn check(&self) -> Result<(), String> {
        self.reflectance
            .check(|c| check_reflectance(c, "reflectance"))
    }

    /// fr and the pdf read cos θ alone.
    #[inline]
    fn depends_on_azimuth(&self) -> bool {
        false
    }
}
