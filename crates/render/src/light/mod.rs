//! Lights at render time, one file per emitter kind: what each emits, how
//! each is sampled from a shading point, and the density of a direction that
//! reaches it — which MIS needs for directions drawn by other techniques.
//!
//! The interface speaks directions, as pbrt-v4's `SampleLi`/`PDF_Li` and
//! Mitsuba 3's `sample_direction`/`pdf_direction` do: [`Light::sample`]
//! returns the direction to the light, the radiance arriving along it, its
//! distance and its density in solid angle — or the marker of a delta light
//! — and [`Light::pdf`] gives that density for a direction that met the
//! light. Area lights sample their surface through [`ShapeSampler`], by area
//! or by solid angle ([`LightSampling`]); an area density is converted by the
//! one function [`sampling::pdf::area_to_solid_angle`]
//! (dω = |cos θq| / ‖p − q‖² dq), so the lecture's area-measure estimator
//! (`light-area`) is the same code with another technique.
//!
//! Adding a kind: a file with its struct implementing [`Emitter`], a variant
//! of [`Light`], and its arm in `each_light!`.
//!
//! [`ShapeSampler`]: crate::shape::ShapeSampler

mod area;
mod bvh;
mod constant;
mod directional;
mod envmap;
mod point;
mod spot;

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};

pub use area::AreaLight;
pub use bvh::{LightBounds, LightBvh};
pub use constant::ConstantLight;
pub use directional::DirectionalLight;
pub use envmap::EnvironmentMap;
pub use point::PointLight;
pub use spot::SpotLight;

use crate::scene::Rgb;

/// How a light's surface is sampled from a shading point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightSampling {
    /// Uniform points on the surface, then dω = |cos θq| / ‖p − q‖² dq.
    /// Lights at infinity have no surface: they sample their solid angle.
    Area,
    /// Directions uniform in the solid angle the light subtends (the cone of a
    /// sphere, spherical triangles and rectangles); area where not available.
    SolidAngle,
    /// Per light and shading point, whichever pays: the cone for spheres (as
    /// cheap as area sampling, and never wastes a sample on the far side);
    /// for polygons, solid angle where the light looks large
    /// ([`SOLID_ANGLE_THRESHOLD`]), where area sampling's 1/d² and cos θq
    /// factors vary most, and area sampling elsewhere, where the two
    /// densities nearly agree and the spherical setup (a few `atan2`) would
    /// cost more than it saves. The path tracer's default.
    Auto,
}

/// Approximate solid angle (sr) above which [`LightSampling::Auto`] samples
/// a polygon light by solid angle.
pub const SOLID_ANGLE_THRESHOLD: f32 = 0.1;

/// Where light is sampled from: the shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightContext {
    /// The shading point's position.
    pub position: Vec3,
    /// Its unit shading normal, or zero where there is none (the light
    /// BVH's receiver cosine is then left out; either side counts).
    pub normal: Vec3,
}

impl LightContext {
    /// The context of a point without a surface (no receiver cosine).
    pub fn at(position: Vec3) -> Self {
        Self {
            position,
            normal: Vec3::ZERO,
        }
    }
}

/// A point of a light's surface, where a ray met it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightPoint {
    /// The point.
    pub position: Vec3,
    /// The unit geometric normal there (front side).
    pub normal: Vec3,
}

/// A sampled direction towards a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the shading point to the light.
    pub wi: Vec3,
    /// Distance to the light point along `wi` (infinite for the environment).
    pub distance: f32,
    /// Radiance arriving along `wi` (intensity / d² for a point light).
    pub radiance: Rgb,
    /// Density of `wi` in solid angle, or the delta marker of a light that no
    /// other technique can sample.
    pub pdf: Density<SolidAngle>,
}

/// What every kind of light provides, each in its own file. The methods
/// with a default are the ones a kind may do without: a light without a
/// surface emits from no point, one at a finite distance sends nothing to
/// rays that leave the scene, and only delta lights are skipped by direction
/// sampling.
pub trait Emitter {
    /// The kind's name in scene files (Mitsuba's plugin name).
    const NAME: &'static str;

    /// A direction towards the light from `ctx`, from the uniform numbers
    /// `u`, with `technique` where the light has a choice (area lights).
    fn sample(&self, ctx: &LightContext, u: Vec2, technique: LightSampling) -> Option<LightSample>;

    /// The density with which [`Emitter::sample`] returns the unit
    /// direction `wi`, which meets the light at `point` (`None` for lights
    /// without a surface). Zero for delta lights.
    fn pdf(
        &self,
        ctx: &LightContext,
        wi: Vec3,
        point: Option<&LightPoint>,
        technique: LightSampling,
    ) -> Pdf<SolidAngle>;

    /// Total emitted power (W per channel), what `--light-pick power` weighs.
    fn power(&self) -> Rgb;

    /// Finite numbers, non-negative emission; the error says what is wrong.
    fn check(&self) -> Result<(), String>;

    /// Radiance leaving the light's surface at `point` towards the unit
    /// direction `w`.
    fn emitted(&self, _point: &LightPoint, _w: Vec3) -> Rgb {
        Rgb::ZERO
    }

    /// Radiance arriving along a ray of unit direction `direction` that
    /// leaves the scene.
    fn radiance_from_infinity(&self, _direction: Vec3) -> Rgb {
        Rgb::ZERO
    }

    /// Surface area of a light with a surface.
    fn area(&self) -> Option<f32> {
        None
    }

    /// Where the light is and towards where it emits, for the light BVH;
    /// `None` for lights without a place (at infinity), picked beside it.
    fn bounds(&self) -> Option<LightBounds> {
        None
    }

    /// Whether no ray (of direction sampling) can hit the light.
    fn is_delta(&self) -> bool {
        false
    }

    /// Whether the light lies at infinity (rays that leave the scene see it).
    fn is_infinite(&self) -> bool {
        false
    }
}

/// `$body` for the kind of light `$light` holds, bound to `$kind`: the one
/// place that lists the kinds.
macro_rules! each_light {
    ($light:expr, $kind:ident => $body:expr) => {
        match $light {
            Light::Area($kind) => $body,
            Light::Point($kind) => $body,
            Light::Spot($kind) => $body,
            Light::Directional($kind) => $body,
            Light::Constant($kind) => $body,
            Light::Environment($kind) => $body,
        }
    };
}

/// The closed set of lights.
// Area lights carry their precomputed sampling setup inline: a box would cost
// an indirection per light sample to save memory on a few point lights.
// `repr(u8)`: a tag byte of its own, one compare per match, where the niche
// the compiler chose otherwise (inside the area light) took several.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
#[repr(u8)]
pub enum Light {
    /// A one-sided area emitter of uniform radiance.
    Area(AreaLight),
    /// An isotropic point light (a delta light: only light sampling sees it).
    Point(PointLight),
    /// A point light with an angular falloff (a delta light).
    Spot(SpotLight),
    /// Light from one direction at infinity (a delta light).
    Directional(DirectionalLight),
    /// Radiance from every direction at infinity.
    Constant(ConstantLight),
    /// Radiance at infinity from a latitude-longitude image.
    Environment(EnvironmentMap),
}

impl fmt::Display for Light {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        each_light!(self, kind => kind.fmt(f))
    }
}

impl Light {
    /// Sample a direction towards the light from `ctx` with `technique` (for
    /// area lights), from the uniform numbers `u`. Inline: as a call, the
    /// integrators spilled their shading frame around it (every vector
    /// register is caller-saved).
    #[inline]
    pub fn sample(
        &self,
        ctx: &LightContext,
        u: Vec2,
        technique: LightSampling,
    ) -> Option<LightSample> {
        each_light!(self, kind => kind.sample(ctx, u, technique))
    }

    /// The density with which [`Light::sample`] from `ctx` returns the unit
    /// direction `wi`, which meets the light at `point` (`None` for lights
    /// without a surface). Zero for delta lights. Inline: it costs fewer
    /// instructions in both integrators (docs/performance.md).
    #[inline]
    pub fn pdf(
        &self,
        ctx: &LightContext,
        wi: Vec3,
        point: Option<&LightPoint>,
        technique: LightSampling,
    ) -> Pdf<SolidAngle> {
        each_light!(self, kind => kind.pdf(ctx, wi, point, technique))
    }

    /// Radiance leaving the light's surface at `point` towards the unit
    /// direction `w` (zero for lights without a surface).
    #[inline]
    pub fn emitted(&self, point: &LightPoint, w: Vec3) -> Rgb {
        each_light!(self, kind => kind.emitted(point, w))
    }

    /// Radiance arriving along a ray of unit direction `direction` that
    /// leaves the scene, from a light at infinity (zero for other lights).
    #[inline]
    pub fn radiance_from_infinity(&self, direction: Vec3) -> Rgb {
        each_light!(self, kind => kind.radiance_from_infinity(direction))
    }

    /// Total emitted power (W per channel): π · area · L for a one-sided
    /// Lambertian emitter, 4π I for a point light, ∫ I f dω for a spot, and
    /// for lights at infinity the power through a disk of radius 1 (scene-size
    /// free): π · 4π L for the environment, π E for a directional light.
    pub fn power(&self) -> Rgb {
        each_light!(self, kind => kind.power())
    }

    /// Surface area of an area light; `None` for lights without a surface.
    pub fn area(&self) -> Option<f32> {
        each_light!(self, kind => kind.area())
    }

    /// Its bounds for the light BVH ([`Emitter::bounds`]).
    pub fn bounds(&self) -> Option<LightBounds> {
        each_light!(self, kind => kind.bounds())
    }

    /// Whether no ray (of BSDF sampling) can hit the light.
    pub fn is_delta(&self) -> bool {
        each_light!(self, kind => kind.is_delta())
    }

    /// Whether the light lies at infinity (rays that leave the scene see it).
    pub fn is_infinite(&self) -> bool {
        each_light!(self, kind => kind.is_infinite())
    }

    /// Whether the light's numbers are usable (finite, emission
    /// non-negative); the error says what is wrong. An area light's shape is
    /// checked with the shapes.
    pub fn check(&self) -> Result<(), String> {
        each_light!(self, kind => kind.check())
    }

    /// The light's kind as the scene file names it (`area`, `point`,
    /// `constant`, `envmap`).
    pub fn kind_name(&self) -> &'static str {
        fn name<K: Emitter>(_: &K) -> &'static str {
            K::NAME
        }
        each_light!(self, kind => name(kind))
    }
}

/// `(r, g, b)` with four decimals, for descriptions.
fn rgb(c: Rgb) -> String {
    format!("({:.4}, {:.4}, {:.4})", c.x, c.y, c.z)
}
