//! Mitsuba's `roughdielectric`: a rough interface between two dielectrics
//! (Walter et al. 2007, "Microfacet models for refraction through rough
//! surfaces"; Mitsuba 3, `src/bsdfs/roughdielectric.cpp`), both sides its
//! own. With `η` the relative index on the side of `wo` (interior/exterior
//! outside, its reciprocal inside) and `m` the generalised half vector —
//! `wo + wi` for a reflection, `wo + η wi` for a refraction, turned to the
//! macrosurface's side —
//!
//! - reflection: `fr = F(wo·m) D(m) G(wo, wi, m) / (4 |cos θo| |cos θi|)`;
//! - refraction: `fr = (1 − F) D G |wo·m| |wi·m| / (|cos θo| |cos θi|
//!   (wo·m + η wi·m)²)` (Walter's eq. 21 with its `ηo²` for radiance),
//!   which is reciprocal in the generalised sense `fr(wo, wi)/ηi² =
//!   fr(wi, wo)/ηo²`.
//!
//! Sampled by drawing `m` from the normals visible from `wo` (mirrored to
//! the outside when `wo` is inside), then reflecting with probability
//! `F(wo·m)` or refracting: density `D_wo(m) · {F, 1 − F} · |∂ωm/∂ωi|`, the
//! Jacobians `1/(4 |wi·m|)` and `η² |wi·m| / (wo·m + η wi·m)²` (Walter's eqs.
//! 14 and 17). A reflection that leaves below the surface, or a refraction
//! that stays on the side of `wo`, draws nothing (Mitsuba weights it 0), so
//! the density counts only the valid routes.

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};

use super::dielectric::check_eta;
use super::microfacet::Roughness;
use super::{BsdfFlags, BsdfModel, Sampled, fresnel};
use crate::scene::Rgb;
use crate::scene::validate::check_reflectance;
use crate::texture::Texture;

/// A rough dielectric interface.
#[derive(Clone, Debug, PartialEq)]
pub struct RoughDielectric {
    /// The microfacet normals.
    pub roughness: Roughness,
    /// The relative index of refraction, interior over exterior (≠ 1).
    pub eta: f32,
    /// A factor on the reflection (Mitsuba's default 1).
    pub specular_reflectance: Texture<Rgb>,
    /// A factor on the transmission (Mitsuba's default 1).
    pub specular_transmittance: Texture<Rgb>,
}

/// The configuration of a pair of directions.
struct Half {
    /// The generalised half vector, on the macrosurface's outer side.
    m: Vec3,
    /// `wo · m` and `wi · m`, in f64: a refraction's `wo·m + η wi·m`
    /// cancels, and f32 would differ between `f(wo, wi)` and `f(wi, wo)`.
    om: f64,
    im: f64,
    /// The relative index on the side of `wo`.
    eta: f64,
    /// Whether `wi` is on the side of `wo`.
    reflect: bool,
}

impl RoughDielectric {
    /// The half vector of `wo`, `wi`, if both see it from their sides.
    #[inline]
    fn half(&self, wo: Vec3, wi: Vec3) -> Option<Half> {
        if wo.z == 0.0 || wi.z == 0.0 {
            return None;
        }
        let reflect = wo.z * wi.z > 0.0;
        let eta = if wo.z > 0.0 {
            f64::from(self.eta)
        } else {
            1.0 / f64::from(self.eta)
        };
        let (o, i) = (wo.as_dvec3(), wi.as_dvec3());
        let m = (o + i * if reflect { 1.0 } else { eta }).normalize();
        let m = if m.z < 0.0 { -m } else { m };
        let (om, im) = (o.dot(m), i.dot(m));
        // Each direction must see the microfacet from its own side.
        if !(om * o.z > 0.0 && im * i.z > 0.0) {
            return None;
        }
        Some(Half {
            m: m.as_vec3(),
            om,
            im,
            eta,
            reflect,
        })
    }

    /// The Fresnel reflectance at the half vector: of `wo·m` for a
    /// reflection, and for a refraction of the cosine on the outside (the
    /// same by Snell's law, and well-conditioned where the inside's is not:
    /// near the critical angle `1 − F` grows like √(cos θ − cos θc)).
    #[inline]
    fn fresnel(&self, om: f64, im: f64, reflect: bool) -> f32 {
        let cos = if reflect || om > 0.0 { om } else { im };
        fresnel::dielectric(cos as f32, self.eta).reflectance
    }

    /// `wo` turned to the outside, where normals are sampled from.
    #[inline]
    fn outside(wo: Vec3) -> Vec3 {
        if wo.z < 0.0 { -wo } else { wo }
    }
}

impl fmt::Display for RoughDielectric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "roughdielectric, {}, eta {}, specular_reflectance {}, specular_transmittance {}",
            self.roughness, self.eta, self.specular_reflectance, self.specular_transmittance
        )
    }
}

impl BsdfModel for RoughDielectric {
    const NAME: &'static str = "roughdielectric";

    /// Walter et al.'s reflection or refraction term.
    fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        let Some(Half {
            m,
            om,
            im,
            eta,
            reflect,
        }) = self.half(wo, wi)
        else {
            return Rgb::ZERO;
        };
        let mf = self.roughness.at(uv);
        let d = mf.d(m);
        if d == 0.0 {
            return Rgb::ZERO;
        }
        let f = self.fresnel(om, im, reflect);
        let g = mf.g(wo, wi, m);
        let cosines = (wo.z * wi.z).abs();
        if reflect {
            self.specular_reflectance.eval(uv) * (f * d * g / (4.0 * cosines))
        } else {
            let denominator = om + eta * im;
            let value =
                f64::from((1.0 - f) * d * g / cosines) * (om * im / (denominator * denominator));
            self.specular_transmittance.eval(uv) * value.abs() as f32
        }
    }

    /// `D_wo(m) · {F, 1 − F} · |∂ωm/∂ωi|`.
    fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        let Some(Half {
            m,
            om,
            im,
            eta,
            reflect,
        }) = self.half(wo, wi)
        else {
            return Pdf::ZERO;
        };
        let mf = self.roughness.at(uv);
        let f = f64::from(self.fresnel(om, im, reflect));
        let (pick, jacobian) = if reflect {
            (f, 1.0 / (4.0 * im.abs()))
        } else {
            let denominator = om + eta * im;
            (1.0 - f, eta * eta * im.abs() / (denominator * denominator))
        };
        let normal = f64::from(self.roughness.pdf(&mf, Self::outside(wo), m));
        Pdf::new((normal * pick * jacobian) as f32)
    }

    /// A visible normal, then reflection with probability `F` or refraction.
    fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, u: Vec2, uv: Vec2) -> Option<Sampled> {
        if wo.z == 0.0 {
            return None;
        }
        let mf = self.roughness.at(uv);
        let m = self.roughness.sample(&mf, Self::outside(wo), u);
        let fr = fresnel::dielectric(wo.dot(m), self.eta);
        let wi = if lobe() < fr.reflectance {
            let wi = fresnel::reflect_about(wo, m);
            (wi.z * wo.z > 0.0).then_some(wi)
        } else {
            let wi = fresnel::refract(wo, m, fr.cos_t, fr.eta_ti);
            (wi.z * wo.z < 0.0).then_some(wi)
        }?;
        Some(Sampled::Continuous(wi))
    }

    fn flags(&self) -> BsdfFlags {
        BsdfFlags::GLOSSY_REFLECTION.union(BsdfFlags::GLOSSY_TRANSMISSION)
    }

    /// What a smooth interface scatters at normal incidence from outside.
    fn albedo(&self, uv: Vec2) -> Rgb {
        let f = fresnel::dielectric(1.0, self.eta).reflectance;
        self.specular_reflectance.eval(uv) * f + self.specular_transmittance.eval(uv) * (1.0 - f)
    }

    /// Roughness ≥ 0, `eta > 0` and ≠ 1 (no half vector refracts through an
    /// interface that does not bend light), the factors in [0, 1].
    fn check(&self) -> Result<(), String> {
        self.roughness.check()?;
        check_eta(self.eta)?;
        if self.eta == 1.0 {
            return Err("the indices of refraction must differ (int_ior ≠ ext_ior)".into());
        }
        self.specular_reflectance
            .check(|c| check_reflectance(c, "specular_reflectance"))?;
        self.specular_transmittance
            .check(|c| check_reflectance(c, "specular_transmittance"))
    }
}
