//! Mitsuba's `conductor`: a smooth metal, a delta reflection of weight
//! `F(cos θo) · specular_reflectance`, with `F` the conductor Fresnel
//! reflectance of the complex index `eta + i k` ([`super::fresnel::conductor`];
//! Mitsuba 3, `src/bsdfs/conductor.cpp`). `eta`, `k` come from a `material`
//! preset ([`super::ior::conductor`]; Mitsuba's default `none` is a perfect
//! mirror) or are given.

use std::fmt;

use glam::{Vec2, Vec3};

use super::{BsdfFlags, BsdfModel, DeltaSample, Sampled, fresnel};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A smooth conductor.
#[derive(Clone, Debug, PartialEq)]
pub struct Conductor {
    /// The real part of the relative index of refraction.
    pub eta: Texture<Rgb>,
    /// The imaginary part (extinction).
    pub k: Texture<Rgb>,
    /// A factor on the reflectance (Mitsuba's default 1).
    pub specular_reflectance: Texture<Rgb>,
}

impl fmt::Display for Conductor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "conductor, eta {}, k {}, specular_reflectance {}",
            self.eta, self.k, self.specular_reflectance
        )
    }
}

impl BsdfModel for Conductor {
    const NAME: &'static str = "conductor";

    /// The mirror direction, weight `F(cos θo) · specular_reflectance`.
    fn sample(&self, wo: Vec3, _lobe: impl FnOnce() -> f32, _u: Vec2, uv: Vec2) -> Option<Sampled> {
        let f = fresnel::conductor(wo.z, self.eta.eval(uv), self.k.eval(uv));
        Some(Sampled::Delta(DeltaSample {
            wi: fresnel::reflect(wo),
            weight: f * self.specular_reflectance.eval(uv),
            null: false,
        }))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::DELTA_REFLECTION
    }

    /// The reflectance at normal incidence.
    fn albedo(&self, uv: Vec2) -> Rgb {
        fresnel::conductor(1.0, self.eta.eval(uv), self.k.eval(uv))
            * self.specular_reflectance.eval(uv)
    }

    /// `eta`, `k` ≥ 0 and the specular reflectance in [0, 1].
    fn check(&self) -> Result<(), String> {
        check_index(&self.eta, "eta")?;
        check_index(&self.k, "k")?;
        self.specular_reflectance
            .check(|c| check_reflectance(c, "specular_reflectance"))
    }
}

/// Every channel of `index` is a finite number ≥ 0.
pub(super) fn check_index(index: &Texture<Rgb>, what: &str) -> Result<(), String> {
    index.check(|c| {
        if c.is_finite() && c.min_element() >= 0.0 {
            Ok(())
        } else {
            Err(format!("{what} {c} is not a non-negative index"))
        }
    })
}
