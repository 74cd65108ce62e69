//! Mitsuba's `roughconductor`: a rough metal, the Cook–Torrance microfacet
//! reflection `fr = F(wo·h) D(h) G(wo, wi, h) / (4 cos θo cos θi) ·
//! specular_reflectance` with `h` the half vector, Beckmann or GGX normals
//! of (textured, possibly anisotropic) roughness, and the conductor Fresnel
//! reflectance (Walter et al. 2007; Mitsuba 3, `src/bsdfs/roughconductor.cpp`).
//! Sampled by reflecting `wo` about a normal drawn from the normals visible
//! from `wo` (Heitz & d'Eon 2014; or from `D cos θm` without
//! `sample_visible`): density `D_wo(h) / (4 |wo·h|)`, the half-vector
//! Jacobian `dωh/dωi = 1/(4 |wi·h|)` (Walter et al., eq. 14).

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};

use super::conductor::check_index;
use super::microfacet::Roughness;
use super::{BsdfFlags, BsdfModel, Sampled, fresnel};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A rough conductor.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughConductor {
    /// The microfacet normals.
    pub roughness: Roughness,
    /// The real part of the relative index of refraction.
    pub eta: Texture<Rgb>,
    /// The imaginary part (extinction).
    pub k: Texture<Rgb>,
    /// A factor on the reflectance (Mitsuba's default 1).
    pub specular_reflectance: Texture<Rgb>,
}

impl fmt::Display for RoughConductor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "roughconductor, {}, eta {}, k {}, specular_reflectance {}",
            self.roughness, self.eta, self.k, self.specular_reflectance
        )
    }
}

impl BsdfModel for RoughConductor {
    const NAME: &'static str = "roughconductor";

    /// `F(wo·h) D(h) G(wo, wi, h) / (4 cos θo cos θi) · specular_reflectance`.
    fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        let h = (wo + wi).normalize();
        let mf = self.roughness.at(uv);
        let d = mf.d(h);
        if d == 0.0 {
            return Rgb::ZERO;
        }
        let g = mf.g(wo, wi, h);
        let f = fresnel::conductor(wo.dot(h), self.eta.eval(uv), self.k.eval(uv));
        f * self.specular_reflectance.eval(uv) * (d * g / (4.0 * wo.z * wi.z))
    }

    /// `D_wo(h) / (4 |wo·h|)` where both directions see `h`.
    fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        let h = (wo + wi).normalize();
        if wo.dot(h) <= 0.0 || wi.dot(h) <= 0.0 {
            return Pdf::ZERO;
        }
        let mf = self.roughness.at(uv);
        Pdf::new(self.roughness.pdf(&mf, wo, h) / (4.0 * wo.dot(h)))
    }

    /// `wo` reflected about a sampled normal.
    fn sample(&self, wo: Vec3, _lobe: impl FnOnce() -> f32, u: Vec2, uv: Vec2) -> Option<Sampled> {
        let mf = self.roughness.at(uv);
        let m = self.roughness.sample(&mf, wo, u);
        Some(Sampled::Continuous(fresnel::reflect_about(wo, m)))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::GLOSSY_REFLECTION
    }

    /// The reflectance at normal incidence.
    fn albedo(&self, uv: Vec2) -> Rgb {
        fresnel::conductor(1.0, self.eta.eval(uv), self.k.eval(uv))
            * self.specular_reflectance.eval(uv)
    }

    /// Roughness ≥ 0, `eta`, `k` ≥ 0 and the specular reflectance in [0, 1].
    fn check(&self) -> Result<(), String> {
        self.roughness.check()?;
        check_index(&self.eta, "eta")?;
        check_index(&self.k, "k")?;
        self.specular_reflectance
            .check(|c| check_reflectance(c, "specular_reflectance"))
    }
}
