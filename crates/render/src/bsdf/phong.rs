//! mcrender's `phong`, the lecture's normalised Blinn-Phong BSDF (DESIGN.md
//! §1.4): fr = kd/π + ks N(m) cos^m θh, kd + ks ≤ 1 per channel, with the
//! exact normalisation `N(m) = (m + 2)(m + 4) / (8π (m + 2^(−m/2)))`, for
//! which the glossy lobe's directional albedo at normal incidence is `ks`
//! (Sloan & Hoffman's integral `∫ cos^m θh cos θi dωi = 8π (m + 2^(−m/2)) /
//! ((m + 2)(m + 4))` with `θi = 2θh`); the albedo falls off towards grazing,
//! so it never exceeds `ks`. The lecture's `(m + 8)/(8π)` approximates it and
//! overshoots `ks` by up to 7.5 % near m ≈ 9 (docs/strategies.md).
//! Sampled by picking the diffuse or the glossy lobe with probability ∝
//! their albedos (the mean over channels), then cosine or half-vector cos^m
//! sampling; its density is the mixture of both lobes' densities, as MIS
//! needs.

use std::f32::consts::FRAC_1_PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use super::{BsdfFlags, BsdfModel, Sampled};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A normalised Blinn-Phong reflector: a diffuse and a glossy lobe.
#[derive(Clone, Debug, PartialEq)]
pub struct Phong {
    /// Diffuse reflectance kd (default 0.5).
    pub diffuse: Texture<Rgb>,
    /// Specular reflectance ks (default 0.2).
    pub specular: Texture<Rgb>,
    /// The exponent m ≥ 0 (default 30).
    exponent: f32,
    /// `N(m)`.
    normalization: f32,
}

impl fmt::Display for Phong {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "phong, diffuse {}, specular {}, exponent {}",
            self.diffuse, self.specular, self.exponent
        )
    }
}

impl Phong {
    /// The lobes kd, ks and the exponent m.
    pub fn new(
        diffuse: impl Into<Texture<Rgb>>,
        specular: impl Into<Texture<Rgb>>,
        exponent: f32,
    ) -> Self {
        Self {
            diffuse: diffuse.into(),
            specular: specular.into(),
            exponent,
            normalization: normalization(exponent),
        }
    }

    /// The exponent m.
    pub fn exponent(&self) -> f32 {
        self.exponent
    }

    /// The probability of sampling the diffuse lobe: its share of the two
    /// lobes' albedos (the mean over channels); 1 when both are black.
    #[inline(always)]
    pub fn diffuse_probability(&self, uv: Vec2) -> f32 {
        let (d, s) = (mean(self.diffuse.eval(uv)), mean(self.specular.eval(uv)));
        if d + s > 0.0 { d / (d + s) } else { 1.0 }
    }
}

impl BsdfModel for Phong {
    const NAME: &'static str = "phong";

    /// fr = kd/π + ks N(m) cos^m θh.
    #[inline(always)]
    fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        let h = (wo + wi).normalize();
        let glossy = self.normalization * h.z.max(0.0).powf(self.exponent);
        self.diffuse.eval(uv) * FRAC_1_PI + self.specular.eval(uv) * glossy
    }

    /// The mixture density of the two lobes' sampling.
    #[inline(always)]
    fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        let p = self.diffuse_probability(uv);
        let diffuse = warp::cosine_hemisphere_pdf(wi);
        diffuse * p + warp::blinn_phong_reflection_pdf(wo, wi, self.exponent) * (1.0 - p)
    }

    /// A direction from the lobe the number `lobe` picks.
    #[inline(always)]
    fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, u: Vec2, uv: Vec2) -> Option<Sampled> {
        Some(Sampled::Continuous(
            if lobe() >= self.diffuse_probability(uv) {
                warp::sample_blinn_phong_reflection(u, wo, self.exponent)
            } else {
                warp::sample_cosine_hemisphere(u)
            },
        ))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::DIFFUSE_REFLECTION.union(BsdfFlags::GLOSSY_REFLECTION)
    }

    /// kd + ks, what the `albedo` debug integrator shows.
    fn albedo(&self, uv: Vec2) -> Rgb {
        self.diffuse.eval(uv) + self.specular.eval(uv)
    }

    /// kd, ks and kd + ks in [0, 1] (energy conservation), m ≥ 0.
    fn check(&self) -> Result<(), String> {
        self.diffuse
            .check(|c| check_reflectance(c, "diffuse_reflectance"))?;
        self.specular
            .check(|c| check_reflectance(c, "specular_reflectance"))?;
        if let (Some(kd), Some(ks)) = (self.diffuse.constant(), self.specular.constant()) {
            check_reflectance(kd + ks, "diffuse + specular reflectance")?;
        }
        let m = self.exponent;
        if !(m.is_finite() && m >= 0.0) {
            return Err(format!("exponent {m} is not a non-negative number"));
        }
        Ok(())
    }
}

/// `N(m) = (m + 2)(m + 4) / (8π (m + 2^(−m/2)))`, in f64.
fn normalization(m: f32) -> f32 {
    let m = f64::from(m);
    ((m + 2.0) * (m + 4.0) / (8.0 * std::f64::consts::PI * (m + (-m / 2.0).exp2()))) as f32
}

#[inline(always)]
fn mean(c: Rgb) -> f32 {
    (c.x + c.y + c.z) / 3.0
}
