//! Mitsuba's `plastic`: a diffuse base under a smooth dielectric coating
//! (Mitsuba 3, `src/bsdfs/plastic.cpp`; Weidlich & Wilkie 2007). With `F`
//! the coating's Fresnel reflectance ([`super::fresnel::dielectric`]) and
//! `η` its relative index:
//!
//! - a delta reflection of weight `F(cos θo) · specular_reflectance`;
//! - a diffuse lobe `fr = ρ' / π · (1/η²) (1 − F(cos θo)) (1 − F(cos θi))`,
//!   light refracted in, reflected by the base of reflectance `ρ`, and out,
//!   with the internal reflections of the coating summed in `ρ'`:
//!   `ρ / (1 − F̄)` (Mitsuba's default) or `ρ / (1 − ρ F̄)` with `nonlinear`,
//!   `F̄` the coating's mean internal reflectance
//!   ([`super::fresnel::diffuse_reflectance`] of `1/η`).
//!
//! The delta lobe is picked with probability ∝ `F(cos θo) w` against
//! `(1 − F(cos θo))(1 − w)` for the diffuse lobe, `w = s̄/(s̄ + ρ̄)` the
//! mean specular reflectance's share (1 for `s̄` when none is given), and
//! the diffuse lobe is sampled ∝ cos θ.

use std::f32::consts::FRAC_1_PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use super::dielectric::check_eta;
use super::{BsdfFlags, BsdfModel, DeltaSample, Sampled, fresnel};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A smooth plastic.
#[derive(Clone, Debug, PartialEq)]
pub struct Plastic {
    /// The coating's relative index of refraction, interior over exterior.
    pub eta: f32,
    /// The base's reflectance ρ (Mitsuba's default 0.5).
    pub diffuse_reflectance: Texture<Rgb>,
    /// A factor on the coating's reflection (Mitsuba's default 1).
    pub specular_reflectance: Texture<Rgb>,
    /// Whether the internal reflections tint (`ρ/(1 − ρ F̄)`).
    pub nonlinear: bool,
    /// `F̄`, the coating's mean reflectance from inside.
    internal_reflectance: f32,
    /// `w`, the specular lobe's share in the lobe choice.
    specular_weight: f32,
}

impl Plastic {
    /// The plastic of coating index `eta` over a base `diffuse_reflectance`,
    /// the coating's reflection scaled by `specular_reflectance` (Mitsuba's
    /// default: none, 1).
    pub fn new(
        eta: f32,
        diffuse_reflectance: Texture<Rgb>,
        specular_reflectance: Option<Texture<Rgb>>,
        nonlinear: bool,
    ) -> Self {
        let specular_weight = specular_weight(&diffuse_reflectance, specular_reflectance.as_ref());
        Self {
            eta,
            diffuse_reflectance,
            specular_reflectance: specular_reflectance.unwrap_or(Texture::Constant(Rgb::ONE)),
            nonlinear,
            internal_reflectance: fresnel::diffuse_reflectance(1.0 / eta),
            specular_weight,
        }
    }

    /// The probability of the delta lobe at `cos θo`.
    #[inline]
    fn specular_probability(&self, fresnel_o: f32) -> f32 {
        let specular = fresnel_o * self.specular_weight;
        let diffuse = (1.0 - fresnel_o) * (1.0 - self.specular_weight);
        if specular + diffuse > 0.0 {
            specular / (specular + diffuse)
        } else {
            1.0
        }
    }
}

/// `w = s̄/(s̄ + ρ̄)`, the specular lobe's share of the mean reflectances
/// (`s̄ = 1` without a specular reflectance), as Mitsuba's plastics weigh
/// their lobe choice.
pub(super) fn specular_weight(diffuse: &Texture<Rgb>, specular: Option<&Texture<Rgb>>) -> f32 {
    let s = specular.map_or(1.0, Texture::mean);
    let d = diffuse.mean();
    if s + d > 0.0 { s / (s + d) } else { 1.0 }
}

/// `ρ` with the coating's internal reflections summed: `ρ / (1 − F̄)`, or
/// `ρ / (1 − ρ F̄)` when `nonlinear`.
#[inline]
pub(super) fn with_internal_reflections(rho: Rgb, internal: f32, nonlinear: bool) -> Rgb {
    if nonlinear {
        rho / (Rgb::ONE - rho * internal)
    } else {
        rho / (1.0 - internal)
    }
}

impl fmt::Display for Plastic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "plastic, eta {}, diffuse_reflectance {}, specular_reflectance {}{}",
            self.eta,
            self.diffuse_reflectance,
            self.specular_reflectance,
            if self.nonlinear { ", nonlinear" } else { "" }
        )
    }
}

impl BsdfModel for Plastic {
    const NAME: &'static str = "plastic";

    /// The diffuse lobe `ρ'/π · (1/η²)(1 − F(cos θo))(1 − F(cos θi))`.
    fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        let f_o = fresnel::dielectric(wo.z, self.eta).reflectance;
        let f_i = fresnel::dielectric(wi.z, self.eta).reflectance;
        let rho = with_internal_reflections(
            self.diffuse_reflectance.eval(uv),
            self.internal_reflectance,
            self.nonlinear,
        );
        rho * (FRAC_1_PI / (self.eta * self.eta) * (1.0 - f_o) * (1.0 - f_i))
    }

    /// The diffuse lobe's `cos θi / π` times its probability.
    fn pdf(&self, wo: Vec3, wi: Vec3, _uv: Vec2) -> Pdf<SolidAngle> {
        let f_o = fresnel::dielectric(wo.z, self.eta).reflectance;
        warp::cosine_hemisphere_pdf(wi) * (1.0 - self.specular_probability(f_o))
    }

    /// The coating's mirror direction, or a cosine-distributed one.
    fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, u: Vec2, uv: Vec2) -> Option<Sampled> {
        let f_o = fresnel::dielectric(wo.z, self.eta).reflectance;
        let p = self.specular_probability(f_o);
        Some(if lobe() < p {
            Sampled::Delta(DeltaSample {
                wi: fresnel::reflect(wo),
                weight: self.specular_reflectance.eval(uv) * (f_o / p),
                null: false,
            })
        } else {
            Sampled::Continuous(warp::sample_cosine_hemisphere(u))
        })
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::DELTA_REFLECTION.union(BsdfFlags::DIFFUSE_REFLECTION)
    }

    /// The base's reflectance.
    fn albedo(&self, uv: Vec2) -> Rgb {
        self.diffuse_reflectance.eval(uv)
    }

    /// `eta > 0`, the reflectances in [0, 1].
    fn check(&self) -> Result<(), String> {
        check_eta(self.eta)?;
        self.diffuse_reflectance
            .check(|c| check_reflectance(c, "diffuse_reflectance"))?;
        self.specular_reflectance
            .check(|c| check_reflectance(c, "specular_reflectance"))
    }
}
