//! BSDFs at render time, one file per model, in the local shading frame
//! (z = shading normal, directions pointing away from the surface;
//! DESIGN.md §1.4). [`Bsdf`] is the closed set of models, each with its
//! value, sampling, density and lobe flags for front-facing directions;
//! [`Material`] is what a surface has: a model on each side (one-sided
//! materials are black from the back, as in Mitsuba; `twosided` mirrors the
//! directions to the front), and it is what integrators call.
//!
//! Parameters that may vary over a surface are [`crate::texture::Texture`]s,
//! evaluated at the shading point's uv. Wrappers of other BSDFs (Mitsuba's
//! `twosided`, later `mask` and `bumpmap`) are fields of [`Material`], not
//! variants of [`Bsdf`]: the enum stays flat, so its dispatch inlines into
//! the integrators (a recursive enum would leave a call per evaluation).

mod diffuse;
mod material;
mod phong;

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};

pub use diffuse::Diffuse;
pub use material::{Material, Sides};
pub use phong::Phong;

use crate::scene::Rgb;

/// The kinds of lobe a BSDF has, as a set: how it scatters (diffuse,
/// glossy, or a delta that only its own sampling can produce) and where
/// (reflection, transmission). Integrators read these rather than the model:
/// a delta lobe is skipped by light sampling and weighted 1 in MIS.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BsdfFlags(u8);

impl BsdfFlags {
    /// A diffuse reflection lobe.
    pub const DIFFUSE_REFLECTION: Self = Self(1);
    /// A glossy reflection lobe.
    pub const GLOSSY_REFLECTION: Self = Self(1 << 1);
    /// A delta reflection lobe (a mirror).
    pub const DELTA_REFLECTION: Self = Self(1 << 2);
    /// A diffuse transmission lobe.
    pub const DIFFUSE_TRANSMISSION: Self = Self(1 << 3);
    /// A glossy transmission lobe.
    pub const GLOSSY_TRANSMISSION: Self = Self(1 << 4);
    /// A delta transmission lobe (smooth glass).
    pub const DELTA_TRANSMISSION: Self = Self(1 << 5);
    /// No lobe (black).
    pub const NONE: Self = Self(0);

    const DELTA: u8 = Self::DELTA_REFLECTION.0 | Self::DELTA_TRANSMISSION.0;
    const TRANSMISSION: u8 =
        Self::DIFFUSE_TRANSMISSION.0 | Self::GLOSSY_TRANSMISSION.0 | Self::DELTA_TRANSMISSION.0;

    /// Both sets.
    #[inline]
    pub const fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// Whether every lobe of `other` is in the set.
    #[inline]
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// Whether some lobe is a delta.
    #[inline]
    pub const fn has_delta(self) -> bool {
        self.0 & Self::DELTA != 0
    }

    /// Whether every lobe is a delta (light sampling can add nothing).
    #[inline]
    pub const fn is_delta_only(self) -> bool {
        self.0 != 0 && self.0 & !Self::DELTA == 0
    }

    /// Whether some lobe transmits.
    #[inline]
    pub const fn has_transmission(self) -> bool {
        self.0 & Self::TRANSMISSION != 0
    }
}

/// A BSDF sample: direction, its pdf and the weight f·|cos θi| / pdf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Incident direction, local frame.
    pub wi: Vec3,
    /// Density of `wi` (the mixture pdf over all lobes).
    pub pdf: Pdf<SolidAngle>,
    /// f(wo, wi) |cos θi| / pdf — what the estimator multiplies by.
    pub weight: Rgb,
}

/// The closed set of BSDF models. Each method takes front-facing directions
/// (both `z > 0`: [`Material`] mirrors a back-side configuration to the
/// front) and the texture coordinates `uv` of the shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// Lambertian (Mitsuba's `diffuse`).
    Diffuse(Diffuse),
    /// Normalised Blinn-Phong (mcrender's `phong`).
    Phong(Phong),
}

impl fmt::Display for Bsdf {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Diffuse(bsdf) => bsdf.fmt(f),
            Self::Phong(bsdf) => bsdf.fmt(f),
        }
    }
}

impl Bsdf {
    /// fr(wo, wi), without the cosine. Always inlined: `#[inline]` left it a
    /// call in the path tracer's bounce.
    #[inline(always)]
    pub fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        match self {
            Self::Diffuse(bsdf) => bsdf.eval(uv),
            Self::Phong(bsdf) => bsdf.eval(wo, wi, uv),
        }
    }

    /// The density with which [`Bsdf::sample`] returns `wi` given `wo`.
    #[inline(always)]
    pub fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        match self {
            Self::Diffuse(bsdf) => bsdf.pdf(wi),
            Self::Phong(bsdf) => bsdf.pdf(wo, wi, uv),
        }
    }

    /// A direction `wi` from `u`, with the lobe picked by the number `lobe`
    /// returns, drawn only where there is a choice (a diffuse BSDF needs no
    /// number for it). Its density is [`Bsdf::pdf`].
    #[inline(always)]
    pub fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, u: Vec2, uv: Vec2) -> Vec3 {
        match self {
            Self::Diffuse(bsdf) => bsdf.sample(u),
            Self::Phong(bsdf) => bsdf.sample(wo, lobe, u, uv),
        }
    }

    /// The lobes.
    #[inline]
    pub fn flags(&self) -> BsdfFlags {
        match self {
            Self::Diffuse(_) => Diffuse::FLAGS,
            Self::Phong(_) => Phong::FLAGS,
        }
    }

    /// Whether fr, the pdf or the sampling read the directions' azimuths
    /// (x and y): a diffuse BSDF reads cos θ alone, so its callers may leave
    /// x and y zero (and skip computing them).
    #[inline]
    pub fn depends_on_azimuth(&self) -> bool {
        !matches!(self, Self::Diffuse(_))
    }

    /// The reflectance an `albedo` debug view shows: the diffuse
    /// reflectance, plus the specular one of a glossy lobe.
    pub fn albedo(&self, uv: Vec2) -> Rgb {
        match self {
            Self::Diffuse(bsdf) => bsdf.albedo(uv),
            Self::Phong(bsdf) => bsdf.albedo(uv),
        }
    }

    /// The model's own constraints on its parameters (ranges, energy
    /// conservation), with what is wrong.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Self::Diffuse(bsdf) => bsdf.check(),
            Self::Phong(bsdf) => bsdf.check(),
        }
    }

    /// The model's name in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Diffuse(_) => "diffuse",
            Self::Phong(_) => "phong",
        }
    }
}
