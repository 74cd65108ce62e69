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
//! [`ShapeSampler`]: crate::shape::ShapeSampler

mod area;
mod constant;
mod point;

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};

pub use area::AreaLight;
pub use constant::ConstantLight;
pub use point::PointLight;

use crate::scene::Rgb;
use crate::scene::validate::{check_emission, check_finite};

/// How a light's surface is sampled from a shading point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightSampling {
    /// Uniform points on the surface, then dω = |cos θq| / ‖p − q‖² dq.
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

/// The closed set of lights.
// Area lights carry their precomputed sampling setup inline: a box would cost
// an indirection per light sample to save memory on a few point lights.
// `repr(u8)`: a tag byte of its own, one compare per match, where the niche
// the compiler chose otherwise (inside the area light) took several.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(u8)]
pub enum Light {
    /// A one-sided area emitter of uniform radiance.
    Area(AreaLight),
    /// An isotropic point light (a delta light: only light sampling sees it).
    Point(PointLight),
    /// Radiance from every direction at infinity.
    Constant(ConstantLight),
}

impl fmt::Display for Light {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let rgb = |c: Rgb| format!("({:.4}, {:.4}, {:.4})", c.x, c.y, c.z);
        match self {
            Self::Area(light) => write!(
                f,
                "area on a {}{}, area {:.4}, radiance {}",
                light.shape().kind_name(),
                if light.flipped() { " (flipped)" } else { "" },
                light.area(),
                rgb(light.radiance())
            ),
            Self::Point(light) => write!(
                f,
                "point at {}, intensity {}",
                rgb(light.position),
                rgb(light.intensity)
            ),
            Self::Constant(light) => write!(f, "constant, radiance {}", rgb(light.radiance)),
        }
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
        match self {
            Self::Area(light) => light.sample(ctx, u, technique),
            Self::Point(light) => light.sample(ctx),
            Self::Constant(light) => Some(light.sample(u)),
        }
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
        match self {
            Self::Area(light) => point.map_or(Pdf::ZERO, |q| light.pdf(ctx, q, technique)),
            Self::Point(_) => Pdf::ZERO,
            Self::Constant(light) => light.pdf(wi),
        }
    }

    /// Radiance leaving the light's surface at `point` towards the unit
    /// direction `w` (zero for lights without a surface).
    #[inline]
    pub fn emitted(&self, point: &LightPoint, w: Vec3) -> Rgb {
        match self {
            Self::Area(light) => light.emitted(point.normal, w),
            Self::Point(_) | Self::Constant(_) => Rgb::ZERO,
        }
    }

    /// Radiance arriving along a ray of unit direction `direction` that
    /// leaves the scene, from a light at infinity (zero for other lights).
    #[inline]
    pub fn radiance_from_infinity(&self, direction: Vec3) -> Rgb {
        match self {
            Self::Constant(light) => light.radiance(direction),
            Self::Area(_) | Self::Point(_) => Rgb::ZERO,
        }
    }

    /// Total emitted power (W per channel): π · area · L for a one-sided
    /// Lambertian emitter, 4π I for a point light, and for the environment
    /// the power through a disk of radius 1, π · 4π L (scene-size free).
    pub fn power(&self) -> Rgb {
        match self {
            Self::Area(light) => light.power(),
            Self::Point(light) => light.power(),
            Self::Constant(light) => light.power(),
        }
    }

    /// Surface area of an area light; `None` for point and environment lights.
    pub fn area(&self) -> Option<f32> {
        match self {
            Self::Area(light) => Some(light.area()),
            Self::Point(_) | Self::Constant(_) => None,
        }
    }

    /// Whether no ray (of BSDF sampling) can hit the light.
    pub fn is_delta(&self) -> bool {
        matches!(self, Self::Point(_))
    }

    /// Whether the light lies at infinity (rays that leave the scene see it).
    pub fn is_infinite(&self) -> bool {
        matches!(self, Self::Constant(_))
    }

    /// Whether the light's numbers are usable (finite, emission
    /// non-negative); the error says what is wrong. An area light's shape is
    /// checked with the shapes.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Self::Area(light) => check_emission(light.radiance(), "emitted radiance"),
            Self::Point(light) => {
                check_finite(&[light.position], "position")?;
                check_emission(light.intensity, "its value")
            }
            Self::Constant(light) => check_emission(light.radiance, "its value"),
        }
    }

    /// The light's kind as the scene file names it (`area`, `point`, `constant`).
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::Area(_) => "area",
            Self::Point(_) => "point",
            Self::Constant(_) => "constant",
        }
    }
}
