//! Mitsuba's `diffuse`: the Lambertian BSDF fr = ρ / π, sampled ∝ cos θ.

use std::f32::consts::FRAC_1_PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use super::BsdfFlags;
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A Lambertian reflector.
#[derive(Clone, Copy, Debug, PartialEq)]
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

    /// fr = ρ / π.
    #[inline(always)]
    pub fn eval(&self, uv: Vec2) -> Rgb {
        self.reflectance.eval(uv) * FRAC_1_PI
    }

    /// cos θi / π.
    #[inline(always)]
    pub fn pdf(&self, wi: Vec3) -> Pdf<SolidAngle> {
        warp::cosine_hemisphere_pdf(wi)
    }

    /// A direction ∝ cos θ.
    #[inline(always)]
    pub fn sample(&self, u: Vec2) -> Vec3 {
        warp::sample_cosine_hemisphere(u)
    }

    /// The reflectance.
    pub fn albedo(&self, uv: Vec2) -> Rgb {
        self.reflectance.eval(uv)
    }

    /// A diffuse lobe.
    pub const FLAGS: BsdfFlags = BsdfFlags::DIFFUSE_REFLECTION;

    /// The reflectance lies in [0, 1].
    pub fn check(&self) -> Result<(), String> {
        self.reflectance
            .check(|c| check_reflectance(c, "reflectance"))
    }
}
