//! Mitsuba's `roughplastic`: a diffuse base under a rough dielectric
//! coating (Mitsuba 3, `src/bsdfs/roughplastic.cpp`; Weidlich & Wilkie
//! 2007 with Kelemen et al.'s albedo scaling). With `D`, `G` the coating's
//! microfacet distribution (isotropic roughness α) and `F` its Fresnel
//! reflectance of relative index `η`:
//!
//! - a glossy reflection `F(wo·h) D(h) G(wo, wi, h) / (4 cos θo cos θi) ·
//!   specular_reflectance`;
//! - a diffuse lobe `ρ' / π · (1/η²) t(cos θo) t(cos θi)`, where `t(μ)` is
//!   the rough coating's transmittance at `μ` (the directional albedo of its
//!   refraction, [`super::microfacet::rough_interface_albedo`]) tabulated
//!   at 64 cosines and interpolated linearly, and `ρ'` sums the internal
//!   reflections as [`super::plastic`] does with the rough coating's mean
//!   internal reflectance `2 ∫ R(μ) μ dμ` (the mean over the same 64
//!   cosines of its reflection's directional albedo from inside).
//!
//! The glossy lobe is picked with probability ∝ `(1 − t(cos θo)) w` against
//! `t(cos θo)(1 − w)`, `w` as plastic's; glossy directions reflect `wo`
//! about a visible normal, diffuse ones are ∝ cos θ. The density is the
//! mixture of both.

use std::f32::consts::FRAC_1_PI;
use std::fmt;
use std::sync::Arc;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use super::dielectric::check_eta;
use super::microfacet::{Distribution, Microfacet, Roughness, rough_interface_albedo};
use super::plastic::{specular_weight, with_internal_reflections};
use super::{BsdfFlags, BsdfModel, Sampled, fresnel};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// Cosines at which the coating's transmittance is tabulated (Mitsuba's
/// `MI_ROUGH_TRANSMITTANCE_RES`).
const TABLE_SIZE: usize = 64;

/// A rough plastic.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughPlastic {
    /// The coating's microfacet normals (isotropic, constant roughness).
    pub roughness: Roughness,
    /// The coating's relative index of refraction, interior over exterior.
    pub eta: f32,
    /// The base's reflectance ρ (Mitsuba's default 0.5).
    pub diffuse_reflectance: Texture<Rgb>,
    /// A factor on the coating's reflection (Mitsuba's default 1).
    pub specular_reflectance: Texture<Rgb>,
    /// Whether the internal reflections tint (`ρ/(1 − ρ R̄)`).
    pub nonlinear: bool,
    /// `t(μ)` at `μ = j/63`, and the mean internal reflectance `R̄`.
    tables: Arc<CoatingTables>,
    /// `w`, the glossy lobe's share in the lobe choice.
    specular_weight: f32,
}

/// What a rough coating of one roughness and index lets through.
#[derive(Debug, PartialEq)]
struct CoatingTables {
    transmittance: [f32; TABLE_SIZE],
    internal_reflectance: f32,
}

impl CoatingTables {
    /// The tables of a coating of distribution `mf` and index `eta`, by
    /// Mitsuba's quadratures (32² nodes for `eta > 1`, else 128²).
    fn new(mf: &Microfacet, eta: f32) -> Self {
        let nodes = |eta: f32| if eta > 1.0 { 32 } else { 128 };
        let direction = |j: usize| {
            let mu = (j as f32 / (TABLE_SIZE - 1) as f32).max(1e-6);
            Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu)
        };
        let transmittance = std::array::from_fn(|j| {
            rough_interface_albedo(mf, direction(j), eta, nodes(eta), true) as f32
        });
        let internal: f64 = (0..TABLE_SIZE)
            .map(|j| {
                let w = direction(j);
                rough_interface_albedo(mf, w, 1.0 / eta, nodes(1.0 / eta), false) * f64::from(w.z)
            })
            .sum();
        Self {
            transmittance,
            internal_reflectance: (2.0 * internal / TABLE_SIZE as f64) as f32,
        }
    }

    /// `t(μ)` by linear interpolation (Mitsuba's `lerp_gather`).
    #[inline]
    fn transmittance(&self, mu: f32) -> f32 {
        let x = mu * (TABLE_SIZE - 1) as f32;
        let i = (x as usize).min(TABLE_SIZE - 2);
        let (a, b) = (self.transmittance[i], self.transmittance[i + 1]);
        a + (b - a) * (x - i as f32)
    }
}

impl RoughPlastic {
    /// The plastic of `distribution` and roughness `alpha`, coating index
    /// `eta`, over a base `diffuse_reflectance`, the coating's reflection
    /// scaled by `specular_reflectance` (Mitsuba's default: none, 1). The
    /// coating's tables are computed here (≈ 10⁶ visible normals).
    pub fn new(
        distribution: Distribution,
        alpha: f32,
        eta: f32,
        diffuse_reflectance: Texture<Rgb>,
        specular_reflectance: Option<Texture<Rgb>>,
        nonlinear: bool,
    ) -> Self {
        let roughness = Roughness::isotropic(distribution, alpha);
        let specular_weight = specular_weight(&diffuse_reflectance, specular_reflectance.as_ref());
        let tables = if eta.is_finite() && eta > 0.0 {
            CoatingTables::new(&roughness.at(Vec2::ZERO), eta)
        } else {
            // Refused by `check`.
            CoatingTables {
                transmittance: [0.0; TABLE_SIZE],
                internal_reflectance: 0.0,
            }
        };
        Self {
            roughness,
            eta,
            diffuse_reflectance,
            specular_reflectance: specular_reflectance.unwrap_or(Texture::Constant(Rgb::ONE)),
            nonlinear,
            tables: Arc::new(tables),
            specular_weight,
        }
    }

    /// The coating's transmittance `t(μ)`.
    pub fn coating_transmittance(&self, mu: f32) -> f32 {
        self.tables.transmittance(mu)
    }

    /// The probability of the glossy lobe given `t(cos θo)`.
    #[inline]
    fn specular_probability(&self, t_o: f32) -> f32 {
        let specular = (1.0 - t_o) * self.specular_weight;
        let diffuse = t_o * (1.0 - self.specular_weight);
        if specular + diffuse > 0.0 {
            specular / (specular + diffuse)
        } else {
            1.0
        }
    }
}

impl fmt::Display for RoughPlastic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "roughplastic, {}, eta {}, diffuse_reflectance {}, specular_reflectance {}{}",
            self.roughness,
            self.eta,
            self.diffuse_reflectance,
            self.specular_reflectance,
            if self.nonlinear { ", nonlinear" } else { "" }
        )
    }
}

impl BsdfModel for RoughPlastic {
    const NAME: &'static str = "roughplastic";

    /// The glossy and the diffuse lobe.
    fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        let h = (wo + wi).normalize();
        let mf = self.roughness.at(uv);
        let d = mf.d(h);
        let glossy = if d > 0.0 {
            let f = fresnel::dielectric(wo.dot(h), self.eta).reflectance;
            self.specular_reflectance.eval(uv) * (f * d * mf.g(wo, wi, h) / (4.0 * wo.z * wi.z))
        } else {
            Rgb::ZERO
        };
        let rho = with_internal_reflections(
            self.diffuse_reflectance.eval(uv),
            self.tables.internal_reflectance,
            self.nonlinear,
        );
        let (t_o, t_i) = (
            self.tables.transmittance(wo.z),
            self.tables.transmittance(wi.z),
        );
        glossy + rho * (FRAC_1_PI / (self.eta * self.eta) * t_o * t_i)
    }

    /// The mixture of `D_wo(h)/(4 |wo·h|)` and `cos θi / π`.
    fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        let p = self.specular_probability(self.tables.transmittance(wo.z));
        let h = (wo + wi).normalize();
        let glossy = if wo.dot(h) > 0.0 && wi.dot(h) > 0.0 {
            let mf = self.roughness.at(uv);
            self.roughness.pdf(&mf, wo, h) / (4.0 * wo.dot(h))
        } else {
            0.0
        };
        Pdf::new(glossy * p) + warp::cosine_hemisphere_pdf(wi) * (1.0 - p)
    }

    /// A reflection about a visible normal, or a cosine-distributed direction.
    fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, u: Vec2, uv: Vec2) -> Option<Sampled> {
        let p = self.specular_probability(self.tables.transmittance(wo.z));
        Some(Sampled::Continuous(if lobe() < p {
            let mf = self.roughness.at(uv);
            fresnel::reflect_about(wo, self.roughness.sample(&mf, wo, u))
        } else {
            warp::sample_cosine_hemisphere(u)
        }))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::GLOSSY_REFLECTION.union(BsdfFlags::DIFFUSE_REFLECTION)
    }

    /// The base's reflectance.
    fn albedo(&self, uv: Vec2) -> Rgb {
        self.diffuse_reflectance.eval(uv)
    }

    /// Roughness ≥ 0, `eta > 0` and ≠ 1, the reflectances in [0, 1].
    fn check(&self) -> Result<(), String> {
        self.roughness.check()?;
        check_eta(self.eta)?;
        if self.eta == 1.0 {
            return Err("the indices of refraction must differ (int_ior ≠ ext_ior)".into());
        }
        self.diffuse_reflectance
            .check(|c| check_reflectance(c, "diffuse_reflectance"))?;
        self.specular_reflectance
            .check(|c| check_reflectance(c, "specular_reflectance"))
    }
}
