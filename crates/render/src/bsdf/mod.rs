//! BSDFs at render time, one file per model, in the local shading frame
//! (z = shading normal, directions pointing away from the surface;
//! DESIGN.md §1.4). [`Bsdf`] is the closed set of models, each with its
//! value, sampling, density and lobe flags; [`Material`] is what a surface
//! has: a model on each side (one-sided reflectors are black from the back,
//! as in Mitsuba; `twosided` mirrors the directions to the front; models
//! that transmit see both sides themselves), and it is what integrators call.
//!
//! A model's `eval` and `pdf` are those of its continuous lobes (diffuse,
//! glossy). A delta lobe (a mirror, smooth glass) has no density and no
//! value at any given direction: only its own sampling can produce its
//! direction, and it returns it with its weight ([`Sampled::Delta`]), which
//! integrators take with the marker [`sampling::pdf::Density::Delta`] —
//! weight 1 in MIS, skipped by light sampling. The Fresnel and microfacet
//! mathematics are pure functions in [`fresnel`] and [`microfacet`].
//!
//! Parameters that may vary over a surface are [`crate::texture::Texture`]s,
//! evaluated at the shading point's uv. Wrappers of other BSDFs (Mitsuba's
//! `twosided`, later `mask` and `bumpmap`) are fields of [`Material`], not
//! variants of [`Bsdf`]: the enum stays flat, so its dispatch inlines into
//! the integrators (a recursive enum would leave a call per evaluation) —
//! for the lecture's models; the others are one out-of-line call away
//! (`hot_bsdf!`), which keeps diffuse scenes' shading code as small as it
//! was before they came.
//!
//! Adding a model: a file with its struct implementing [`BsdfModel`], a
//! variant of [`Bsdf`], and its arm in `each_bsdf!`.

mod conductor;
mod dielectric;
mod diffuse;
pub mod fresnel;
pub mod ior;
mod material;
pub mod microfacet;
mod phong;
mod plastic;
mod rough_conductor;
mod rough_dielectric;
mod rough_plastic;
mod thin_dielectric;

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};

pub use conductor::Conductor;
pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use material::{Material, Scattered, Sides};
pub use phong::Phong;
pub use plastic::Plastic;
pub use rough_conductor::RoughConductor;
pub use rough_dielectric::RoughDielectric;
pub use rough_plastic::RoughPlastic;
pub use thin_dielectric::ThinDielectric;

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
    /// Light passing straight through (a mask's transparency, a thin
    /// sheet's transmission; Mitsuba's `Null`): a delta transmission.
    pub const NULL: Self = Self(1 << 6);
    /// No lobe (black).
    pub const NONE: Self = Self(0);

    const DELTA: u8 = Self::DELTA_REFLECTION.0 | Self::DELTA_TRANSMISSION.0 | Self::NULL.0;
    const TRANSMISSION: u8 = Self::DIFFUSE_TRANSMISSION.0
        | Self::GLOSSY_TRANSMISSION.0
        | Self::DELTA_TRANSMISSION.0
        | Self::NULL.0;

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

/// A BSDF sample: direction, its density and the weight f·|cos θi| / pdf
/// (for a delta lobe, its weight as [`DeltaSample::weight`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Incident direction, local frame.
    pub wi: Vec3,
    /// Density of `wi` (the mixture pdf over the continuous lobes), or the
    /// delta marker.
    pub pdf: Density<SolidAngle>,
    /// What the estimator multiplies by.
    pub weight: Rgb,
}

/// A direction drawn from a delta lobe, with what it carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeltaSample {
    /// The incident direction, local frame.
    pub wi: Vec3,
    /// The lobe's integral `∫ f |cos θi| dωi` over its one direction,
    /// divided by the probability with which the lobe was picked: what the
    /// estimator multiplies by.
    pub weight: Rgb,
    /// Whether the lobe lets light through unchanged in direction (`wi =
    /// −wo`: a mask's transparency, a thin sheet's transmission; Mitsuba's
    /// `Null`), which leaves what the camera sees directly as it was.
    pub null: bool,
}

/// What a model's sampling drew.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampled {
    /// A direction of the continuous lobes, whose density and value are the
    /// model's `pdf` and `eval` there.
    Continuous(Vec3),
    /// A direction of a delta lobe.
    Delta(DeltaSample),
}

/// What every BSDF model provides, each in its own file, at the texture
/// coordinates `uv` of the shading point: for front-facing directions (both
/// `z > 0`: [`Material`] mirrors a back-side configuration to the front), or
/// for any directions where the model transmits ([`BsdfFlags::has_transmission`]:
/// `wo.z < 0` is the inside).
pub trait BsdfModel: fmt::Display {
    /// The model's name in scene files (Mitsuba's plugin name).
    const NAME: &'static str;

    /// fr(wo, wi) of the continuous lobes, without the cosine; by default
    /// zero, for models of delta lobes only (mirrors, smooth glass).
    fn eval(&self, _wo: Vec3, _wi: Vec3, _uv: Vec2) -> Rgb {
        Rgb::ZERO
    }

    /// The density with which [`BsdfModel::sample`] returns `wi` given `wo`
    /// from its continuous lobes (their pick's probability included); by
    /// default zero, for models of delta lobes only.
    fn pdf(&self, _wo: Vec3, _wi: Vec3, _uv: Vec2) -> Pdf<SolidAngle> {
        Pdf::ZERO
    }

    /// A direction `wi` from `u`, with the lobe picked by the number `lobe`
    /// returns, drawn only where there is a choice (a model with one lobe
    /// needs no number for it): of a continuous lobe, with density
    /// [`BsdfModel::pdf`], or of a delta lobe, with its weight; `None` where
    /// the lobe drew nothing it scatters to (a microfacet's reflection
    /// below the surface: `pdf` counts only what is returned).
    fn sample(&self, wo: Vec3, lobe: impl FnOnce() -> f32, u: Vec2, uv: Vec2) -> Option<Sampled>;

    /// The lobes.
    fn flags(&self) -> BsdfFlags;

    /// The reflectance an `albedo` debug view shows.
    fn albedo(&self, uv: Vec2) -> Rgb;

    /// The model's constraints on its parameters (ranges, energy
    /// conservation), with what is wrong.
    fn check(&self) -> Result<(), String>;

    /// Whether fr, the pdf or the sampling read the directions' azimuths
    /// (x and y): a model that reads cos θ alone lets its callers leave x and
    /// y zero (and skip computing them).
    fn depends_on_azimuth(&self) -> bool {
        true
    }
}

/// `$body` for the model `$bsdf` holds, bound to `$model`: the one place
/// that lists the models.
macro_rules! each_bsdf {
    ($bsdf:expr, $model:ident => $body:expr) => {
        match $bsdf {
            Bsdf::Diffuse($model) => $body,
            Bsdf::Phong($model) => $body,
            Bsdf::Conductor($model) => $body,
            Bsdf::RoughConductor($model) => $body,
            Bsdf::Dielectric($model) => $body,
            Bsdf::ThinDielectric($model) => $body,
            Bsdf::RoughDielectric($model) => $body,
            Bsdf::Plastic($model) => $body,
            Bsdf::RoughPlastic($model) => $body,
        }
    };
}

/// The dispatch of the hot methods: the lecture's models (`diffuse`,
/// `phong`) inline into the integrators, every other model through the
/// out-of-line `$rest` (one call, small beside what those models cost),
/// so that the models this renderer has grown leave the code and register
/// use of diffuse scenes as they were.
macro_rules! hot_bsdf {
    ($bsdf:expr, $model:ident => $body:expr, $rest:expr) => {
        match $bsdf {
            Bsdf::Diffuse($model) => $body,
            Bsdf::Phong($model) => $body,
            _ => $rest,
        }
    };
}

/// The closed set of BSDF models ([`BsdfModel`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Bsdf {
    /// Lambertian (Mitsuba's `diffuse`).
    Diffuse(Diffuse),
    /// Normalised Blinn-Phong (mcrender's `phong`).
    Phong(Phong),
    /// A smooth metal (Mitsuba's `conductor`).
    Conductor(Conductor),
    /// A rough metal (Mitsuba's `roughconductor`).
    RoughConductor(RoughConductor),
    /// Smooth glass (Mitsuba's `dielectric`).
    Dielectric(Dielectric),
    /// A thin pane of glass (Mitsuba's `thindielectric`).
    ThinDielectric(ThinDielectric),
    /// Rough glass (Mitsuba's `roughdielectric`).
    RoughDielectric(RoughDielectric),
    /// A smooth coating over a diffuse base (Mitsuba's `plastic`).
    Plastic(Plastic),
    /// A rough coating over a diffuse base (Mitsuba's `roughplastic`).
    RoughPlastic(RoughPlastic),
}

impl fmt::Display for Bsdf {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        each_bsdf!(self, model => model.fmt(f))
    }
}

impl Bsdf {
    /// fr(wo, wi), without the cosine. Always inlined: `#[inline]` left it a
    /// call in the path tracer's bounce.
    #[inline(always)]
    pub fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        hot_bsdf!(self, model => model.eval(wo, wi, uv), self.eval_out_of_line(wo, wi, uv))
    }

    /// The density with which [`Bsdf::sample`] returns `wi` given `wo`.
    #[inline(always)]
    pub fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        hot_bsdf!(self, model => model.pdf(wo, wi, uv), self.pdf_out_of_line(wo, wi, uv))
    }

    /// A direction `wi` ([`BsdfModel::sample`]).
    #[inline(always)]
    pub fn sample(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
        uv: Vec2,
    ) -> Option<Sampled> {
        hot_bsdf!(
            self,
            model => model.sample(wo, lobe, u, uv),
            self.sample_out_of_line(wo, lobe, u, uv)
        )
    }

    /// [`Bsdf::eval`] of the models `hot_bsdf!` does not inline.
    #[inline(never)]
    fn eval_out_of_line(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        each_bsdf!(self, model => model.eval(wo, wi, uv))
    }

    /// [`Bsdf::pdf`] of the models `hot_bsdf!` does not inline.
    #[inline(never)]
    fn pdf_out_of_line(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        each_bsdf!(self, model => model.pdf(wo, wi, uv))
    }

    /// [`Bsdf::sample`] of the models `hot_bsdf!` does not inline.
    #[inline(never)]
    fn sample_out_of_line(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
        uv: Vec2,
    ) -> Option<Sampled> {
        each_bsdf!(self, model => model.sample(wo, lobe, u, uv))
    }

    /// The lobes.
    #[inline]
    pub fn flags(&self) -> BsdfFlags {
        each_bsdf!(self, model => model.flags())
    }

    /// [`BsdfModel::depends_on_azimuth`].
    #[inline]
    pub fn depends_on_azimuth(&self) -> bool {
        each_bsdf!(self, model => model.depends_on_azimuth())
    }

    /// The reflectance an `albedo` debug view shows: the diffuse
    /// reflectance, plus the specular one of a glossy lobe.
    pub fn albedo(&self, uv: Vec2) -> Rgb {
        each_bsdf!(self, model => model.albedo(uv))
    }

    /// The model's own constraints on its parameters (ranges, energy
    /// conservation), with what is wrong.
    pub fn check(&self) -> Result<(), String> {
        each_bsdf!(self, model => model.check())
    }

    /// The model's name in scene files.
    pub fn name(&self) -> &'static str {
        fn name<M: BsdfModel>(_: &M) -> &'static str {
            M::NAME
        }
        each_bsdf!(self, model => name(model))
    }
}
