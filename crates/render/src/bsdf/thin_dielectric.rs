//! Mitsuba's `thindielectric`: a thin sheet of dielectric (a window pane),
//! whose two interfaces bounce light between them without displacing it
//! (Mitsuba 3, `src/bsdfs/thindielectric.cpp`). Two delta lobes on either
//! side: the mirror reflection, picked with probability `R = 2F/(1 + F)` —
//! the sum `F + T²F + T²F³ + …` of the internal reflections, `T = 1 − F` —
//! and straight transmission (`wi = −wo`, a null lobe) with `1 − R`; the
//! weights are `specular_reflectance` and `specular_transmittance`.

use std::fmt;

use glam::{Vec2, Vec3};

use super::dielectric::check_eta;
use super::{BsdfFlags, BsdfModel, DeltaSample, Sampled, fresnel};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A thin dielectric sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct ThinDielectric {
    /// The relative index of refraction, interior over exterior.
    pub eta: f32,
    /// A factor on the reflection (Mitsuba's default 1).
    pub specular_reflectance: Texture<Rgb>,
    /// A factor on the transmission (Mitsuba's default 1).
    pub specular_transmittance: Texture<Rgb>,
}

impl ThinDielectric {
    /// The sheet's reflectance `2F/(1 + F)` at `|cos θ|`.
    #[inline]
    pub fn reflectance(&self, cos: f32) -> f32 {
        let f = fresnel::dielectric(cos.abs(), self.eta).reflectance;
        f * 2.0 / (1.0 + f)
    }
}

impl fmt::Display for ThinDielectric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "thindielectric, eta {}, specular_reflectance {}, specular_transmittance {}",
            self.eta, self.specular_reflectance, self.specular_transmittance
        )
    }
}

impl BsdfModel for ThinDielectric {
    const NAME: &'static str = "thindielectric";

    /// Reflection with probability `R`, else straight through.
    fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, _u: Vec2, uv: Vec2) -> Option<Sampled> {
        let delta = if lobe() < self.reflectance(wo.z) {
            DeltaSample {
                wi: fresnel::reflect(wo),
                weight: self.specular_reflectance.eval(uv),
                null: false,
            }
        } else {
            DeltaSample {
                wi: -wo,
                weight: self.specular_transmittance.eval(uv),
                null: true,
            }
        };
        Some(Sampled::Delta(delta))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::DELTA_REFLECTION.union(BsdfFlags::NULL)
    }

    /// What is scattered at normal incidence: `R r + (1 − R) t`.
    fn albedo(&self, uv: Vec2) -> Rgb {
        let r = self.reflectance(1.0);
        self.specular_reflectance.eval(uv) * r + self.specular_transmittance.eval(uv) * (1.0 - r)
    }

    /// `eta > 0` and the factors in [0, 1].
    fn check(&self) -> Result<(), String> {
        check_eta(self.eta)?;
        self.specular_reflectance
            .check(|c| check_reflectance(c, "specular_reflectance"))?;
        self.specular_transmittance
            .check(|c| check_reflectance(c, "specular_transmittance"))
    }
}
