//! Mitsuba's `dielectric`: a smooth interface between two dielectrics of
//! relative index `eta` = interior / exterior (Mitsuba 3,
//! `src/bsdfs/dielectric.cpp`). Two delta lobes: the mirror reflection,
//! picked with probability `F`, and the refraction (Snell), picked with
//! `1 − F`, `F` the Fresnel reflectance at `cos θo` ([`super::fresnel::dielectric`]).
//! Each sample's weight is its lobe's colour factor: `specular_reflectance`,
//! or `specular_transmittance · (ηi/ηt)²` — radiance is compressed into the
//! smaller solid angle of the denser side (Veach 1997, §5.2). It sees both
//! of its sides: `wo.z < 0` is the inside, where the relative index is
//! `1/eta` and total internal reflection happens.

use std::fmt;

use glam::{Vec2, Vec3};

use super::{BsdfFlags, BsdfModel, DeltaSample, Sampled, fresnel};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A smooth dielectric interface.
#[derive(Clone, Debug, PartialEq)]
pub struct Dielectric {
    /// The relative index of refraction, interior over exterior.
    pub eta: f32,
    /// A factor on the reflection (Mitsuba's default 1).
    pub specular_reflectance: Texture<Rgb>,
    /// A factor on the transmission (Mitsuba's default 1).
    pub specular_transmittance: Texture<Rgb>,
}

impl fmt::Display for Dielectric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "dielectric, eta {}, specular_reflectance {}, specular_transmittance {}",
            self.eta, self.specular_reflectance, self.specular_transmittance
        )
    }
}

impl BsdfModel for Dielectric {
    const NAME: &'static str = "dielectric";

    /// Reflection with probability `F`, else refraction.
    fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, _u: Vec2, uv: Vec2) -> Option<Sampled> {
        let f = fresnel::dielectric(wo.z, self.eta);
        let delta = if lobe() < f.reflectance {
            DeltaSample {
                wi: fresnel::reflect(wo),
                weight: self.specular_reflectance.eval(uv),
                null: false,
            }
        } else {
            DeltaSample {
                wi: Vec3::new(-f.eta_ti * wo.x, -f.eta_ti * wo.y, f.cos_t),
                weight: self.specular_transmittance.eval(uv) * (f.eta_ti * f.eta_ti),
                null: false,
            }
        };
        Some(Sampled::Delta(delta))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::DELTA_REFLECTION.union(BsdfFlags::DELTA_TRANSMISSION)
    }

    /// What is scattered at normal incidence from outside: `F R + (1 − F) T`.
    fn albedo(&self, uv: Vec2) -> Rgb {
        let f = fresnel::dielectric(1.0, self.eta).reflectance;
        self.specular_reflectance.eval(uv) * f + self.specular_transmittance.eval(uv) * (1.0 - f)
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

/// A relative index of refraction is a positive finite number.
pub(super) fn check_eta(eta: f32) -> Result<(), String> {
    if eta.is_finite() && eta > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "the relative index of refraction int_ior / ext_ior = {eta} is not positive"
        ))
    }
}
