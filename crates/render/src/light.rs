//! Lights at render time: what each emits, how each is sampled from a shading
//! point (by area with the change of domain, or by solid angle), and the
//! density of a direction that hits it — which MIS needs for BSDF samples.
//!
//! All densities returned here are with respect to solid angle at the shading
//! point; area densities are converted by the one function
//! [`sampling::pdf::area_to_solid_angle`] (dω = |cos θq| / ‖p − q‖² dq).

use glam::{Vec2, Vec3};
use sampling::Frame;
use sampling::pdf::{Area, Pdf, SolidAngle, area_to_solid_angle};
use sampling::warp::{self, Rectangle, SphericalTriangle};

use crate::scene::Rgb;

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

/// The surface of an area light, world space, front face along `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightShape {
    /// Triangle `p0, p0 + e1, p0 + e2`.
    Triangle {
        /// First vertex.
        p0: Vec3,
        /// `p1 − p0`.
        e1: Vec3,
        /// `p2 − p0`.
        e2: Vec3,
    },
    /// Parallelogram `corner + [0,1]·edge_u + [0,1]·edge_v`.
    Rectangle {
        /// One corner.
        corner: Vec3,
        /// First edge.
        edge_u: Vec3,
        /// Second edge.
        edge_v: Vec3,
    },
    /// Sphere emitting outward.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
    /// Ellipse `center + x·axis_u + y·axis_v`, x² + y² ≤ 1.
    Disk {
        /// Centre.
        center: Vec3,
        /// First semi-axis.
        axis_u: Vec3,
        /// Second semi-axis.
        axis_v: Vec3,
    },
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
    Point {
        /// Position.
        position: Vec3,
        /// Radiant intensity (W/sr).
        intensity: Rgb,
    },
    /// Radiance `radiance` from every direction at infinity.
    Constant {
        /// Radiance.
        radiance: Rgb,
    },
}

/// A one-sided area emitter of uniform radiance, with what sampling it from
/// any shading point shares computed once: the uniform area density, the
/// flat shapes' unit normal, and for [`LightSampling::Auto`] the centroid and
/// the area-weighted normal of polygons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    shape: LightShape,
    radiance: Rgb,
    flipped: bool,
    /// The factor of `n̂ · wi` that gives the emitting face's cosine
    /// `−n̂_front · wi`: 1 if `flipped`, else −1 (chosen once, not per sample).
    cos_sign: f32,
    /// `1 / area`.
    inverse_area: f32,
    /// The unit front normal of the unflipped shape (zero for spheres, whose
    /// normal depends on the point).
    normal: Vec3,
    /// Centroid and `area · n̂` of a polygon (unused zeros for spheres and
    /// disks): [`AreaLight::approximate_solid_angle`].
    centroid: Vec3,
    area_normal: Vec3,
    /// A rectangle's solid-angle setup that does not depend on the shading
    /// point (`None` for other shapes and for parallelograms that are not
    /// rectangles, which are sampled by area).
    rectangle: Option<Rectangle>,
}

/// A sampled light point as seen from the shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the shading point to the light.
    pub wi: Vec3,
    /// The point on the light (meaningless for the environment).
    pub point: Vec3,
    /// Distance to `point` (infinite for the environment).
    pub distance: f32,
    /// Radiance arriving along `wi` (intensity / d² for a point light).
    pub radiance: Rgb,
    /// Density of `wi`; for a delta light the sample's probability is 1 and
    /// `pdf` is infinite by convention (MIS gives the light sample weight 1).
    pub pdf: Pdf<SolidAngle>,
    /// Whether the light is a delta light (no BSDF sample can hit it).
    pub is_delta: bool,
}

impl LightShape {
    /// Surface area.
    pub fn area(&self) -> f32 {
        match *self {
            Self::Triangle { e1, e2, .. } => 0.5 * e1.cross(e2).length(),
            Self::Rectangle { edge_u, edge_v, .. } => edge_u.cross(edge_v).length(),
            Self::Sphere { radius, .. } => 4.0 * std::f32::consts::PI * radius * radius,
            Self::Disk { axis_u, axis_v, .. } => {
                std::f32::consts::PI * axis_u.cross(axis_v).length()
            }
        }
    }

    /// The unit front normal of a flat shape (zero for a sphere).
    fn flat_normal(&self) -> Vec3 {
        match *self {
            Self::Triangle { e1, e2, .. } => e1.cross(e2).normalize(),
            Self::Rectangle { edge_u, edge_v, .. } => edge_u.cross(edge_v).normalize(),
            Self::Disk { axis_u, axis_v, .. } => axis_u.cross(axis_v).normalize(),
            Self::Sphere { .. } => Vec3::ZERO,
        }
    }

    /// A uniform point on the surface and its outward (front) unit normal,
    /// given the shape's [`LightShape::flat_normal`]. Always inlined (into
    /// its two callers): as a call it cost about 40 instructions per light
    /// sample, the match and the returned pair going through memory.
    #[inline(always)]
    fn sample_area(&self, u: Vec2, flat_normal: Vec3) -> (Vec3, Vec3) {
        match *self {
            Self::Triangle { p0, e1, e2 } => {
                let [_, b1, b2] = warp::sample_uniform_triangle(u);
                (p0 + e1 * b1 + e2 * b2, flat_normal)
            }
            Self::Rectangle {
                corner,
                edge_u,
                edge_v,
            } => (
                warp::sample_parallelogram(u, corner, edge_u, edge_v),
                flat_normal,
            ),
            Self::Sphere { center, radius } => {
                let q = warp::sample_sphere_surface(u, center, radius);
                (q, (q - center) / radius)
            }
            Self::Disk {
                center,
                axis_u,
                axis_v,
            } => {
                let d = warp::sample_concentric_disk(u);
                (center + axis_u * d.x + axis_v * d.y, flat_normal)
            }
        }
    }
}

impl AreaLight {
    /// The light `shape` emitting `radiance` from its front face (the back
    /// face if `flipped`, Mitsuba's `flip_normals`).
    pub fn new(shape: LightShape, radiance: Rgb, flipped: bool) -> Self {
        // A triangle's e1 × e2 is twice its area along n̂, a rectangle's once.
        let (centroid, area_normal) = match shape {
            LightShape::Triangle { p0, e1, e2 } => (p0 + (e1 + e2) / 3.0, 0.5 * e1.cross(e2)),
            LightShape::Rectangle {
                corner,
                edge_u,
                edge_v,
            } => (corner + (edge_u + edge_v) * 0.5, edge_u.cross(edge_v)),
            LightShape::Sphere { .. } | LightShape::Disk { .. } => (Vec3::ZERO, Vec3::ZERO),
        };
        let rectangle = match shape {
            LightShape::Rectangle {
                corner,
                edge_u,
                edge_v,
            } => Rectangle::new(corner, edge_u, edge_v),
            _ => None,
        };
        Self {
            shape,
            radiance,
            flipped,
            cos_sign: if flipped { 1.0 } else { -1.0 },
            inverse_area: 1.0 / shape.area(),
            normal: shape.flat_normal(),
            centroid,
            area_normal,
            rectangle,
        }
    }

    /// Its surface.
    pub fn shape(&self) -> &LightShape {
        &self.shape
    }

    /// Emitted radiance (front face only).
    pub fn radiance(&self) -> Rgb {
        self.radiance
    }

    /// Whether the surface's front is flipped.
    pub fn flipped(&self) -> bool {
        self.flipped
    }

    /// The solid angle of a polygon seen from `p`, approximated by its area
    /// projected at its centroid, `A |cos θq| / d²` (capped at 2π); polygons
    /// only (`resolve` settles spheres and disks without it).
    fn approximate_solid_angle(&self, p: Vec3) -> f32 {
        let to = self.centroid - p;
        let d2 = to.length_squared();
        (self.area_normal.dot(to).abs() / (d2 * d2.sqrt())).min(std::f32::consts::TAU)
    }

    /// The technique actually used from `p` for `strategy`: `Auto` resolved.
    #[inline]
    fn resolve(&self, strategy: LightSampling, p: Vec3) -> LightSampling {
        match strategy {
            LightSampling::Auto => match self.shape {
                LightShape::Sphere { .. } => LightSampling::SolidAngle,
                LightShape::Disk { .. } => LightSampling::Area,
                _ if self.approximate_solid_angle(p) > SOLID_ANGLE_THRESHOLD => {
                    LightSampling::SolidAngle
                }
                _ => LightSampling::Area,
            },
            other => other,
        }
    }

    /// [`Light::sample`] for an area light.
    #[inline]
    fn sample(&self, p: Vec3, u: Vec2, strategy: LightSampling) -> Option<LightSample> {
        let (point, normal, pdf) = match self.resolve(strategy, p) {
            LightSampling::SolidAngle => sample_solid_angle(self, p, u)?,
            LightSampling::Area | LightSampling::Auto => {
                let (q, n) = self.shape.sample_area(u, self.normal);
                (q, n, None)
            }
        };
        let to = point - p;
        let d2 = to.length_squared();
        if d2 == 0.0 {
            return None;
        }
        let distance = d2.sqrt();
        let wi = to / distance;
        // −n̂·wi with n̂ the emitting face's normal, the flip as a factor ±1 of
        // the product (exact; a flipped vector was a vector select).
        let cos_q = normal.dot(wi) * self.cos_sign;
        let pdf = pdf
            .unwrap_or_else(|| area_to_solid_angle(Pdf::<Area>::new(self.inverse_area), d2, cos_q));
        if !pdf.is_positive() {
            return None;
        }
        // One-sided: only the front face emits.
        let radiance = if cos_q > 0.0 {
            self.radiance
        } else {
            Rgb::ZERO
        };
        Some(LightSample {
            wi,
            point,
            distance,
            radiance,
            pdf,
            is_delta: false,
        })
    }

    /// [`Light::pdf`] for an area light.
    #[inline]
    fn pdf(&self, p: Vec3, q: Vec3, normal: Vec3, strategy: LightSampling) -> Pdf<SolidAngle> {
        if self.resolve(strategy, p) == LightSampling::SolidAngle
            && let Some(pdf) = solid_angle_pdf(self, p)
        {
            return pdf;
        }
        let to = q - p;
        let d2 = to.length_squared();
        let cos_q = normal.dot(to) / d2.sqrt();
        area_to_solid_angle(Pdf::new(self.inverse_area), d2, cos_q)
    }
}

impl Light {
    /// Sample a direction towards the light from `p` with the given strategy.
    /// Inline: as a call, the integrators spilled their shading frame around
    /// it (every vector register is caller-saved).
    #[inline]
    pub fn sample(&self, p: Vec3, u: Vec2, strategy: LightSampling) -> Option<LightSample> {
        match *self {
            Self::Point {
                position,
                intensity,
            } => {
                let to = position - p;
                let d2 = to.length_squared();
                if d2 == 0.0 {
                    return None;
                }
                let distance = d2.sqrt();
                Some(LightSample {
                    wi: to / distance,
                    point: position,
                    distance,
                    radiance: intensity / d2,
                    pdf: Pdf::new(f32::INFINITY),
                    is_delta: true,
                })
            }
            Self::Constant { radiance } => Some(LightSample {
                wi: warp::sample_uniform_sphere(u),
                point: Vec3::ZERO,
                distance: f32::INFINITY,
                radiance,
                pdf: warp::uniform_sphere_pdf(),
                is_delta: false,
            }),
            Self::Area(ref light) => light.sample(p, u, strategy),
        }
    }

    /// The density with which [`Light::sample`] from `p` would return the
    /// direction to the light point `q` whose front normal is `normal`.
    /// Inline: since `sample_solid_angle` is, it costs fewer instructions
    /// in both integrators (docs/performance.md).
    #[inline]
    pub fn pdf(&self, p: Vec3, q: Vec3, normal: Vec3, strategy: LightSampling) -> Pdf<SolidAngle> {
        match *self {
            Self::Point { .. } => Pdf::ZERO,
            Self::Constant { .. } => warp::uniform_sphere_pdf(),
            Self::Area(ref light) => light.pdf(p, q, normal, strategy),
        }
    }

    /// Radiance leaving the light towards direction `w` (pointing away from the
    /// light) from a point with front normal `normal`; for the environment,
    /// radiance arriving from `−w`.
    pub fn emitted(&self, normal: Vec3, w: Vec3) -> Rgb {
        match *self {
            Self::Area(ref light) if normal.dot(w) > 0.0 => light.radiance,
            Self::Constant { radiance } => radiance,
            _ => Rgb::ZERO,
        }
    }

    /// Total emitted power (W per channel): π · area · L for a one-sided
    /// Lambertian emitter, 4π I for a point light, and for the environment
    /// the power through a disk of radius 1, π · 4π L (scene-size free).
    pub fn power(&self) -> Rgb {
        use std::f32::consts::PI;
        match *self {
            Self::Area(ref light) => light.radiance * (PI * light.shape.area()),
            Self::Point { intensity, .. } => intensity * (4.0 * PI),
            Self::Constant { radiance } => radiance * (4.0 * PI * PI),
        }
    }

    /// Surface area of an area light; `None` for point and environment lights.
    pub fn area(&self) -> Option<f32> {
        match self {
            Self::Area(light) => Some(light.shape.area()),
            Self::Point { .. } | Self::Constant { .. } => None,
        }
    }

    /// Whether no BSDF-sampled ray can hit the light.
    pub fn is_delta(&self) -> bool {
        matches!(self, Self::Point { .. })
    }
}

/// A point on `shape` sampled uniformly in the solid angle it subtends from
/// `p`, its front normal and the solid-angle density, or `None` in the rare
/// configurations where solid-angle sampling does not apply and the caller
/// should fall back to area sampling (the inner `Option`). Always inlined:
/// out of line it kept [`Light::sample`] out of line too, and the callers
/// spilled around both calls (docs/performance.md).
#[allow(clippy::type_complexity)]
#[inline(always)]
fn sample_solid_angle(
    light: &AreaLight,
    p: Vec3,
    u: Vec2,
) -> Option<(Vec3, Vec3, Option<Pdf<SolidAngle>>)> {
    let fallback = || {
        let (q, n) = light.shape.sample_area(u, light.normal);
        Some((q, n, None))
    };
    match light.shape {
        LightShape::Sphere { center, radius } => {
            let Some(cone) = SphereCone::new(center, radius, p) else {
                return fallback();
            };
            let (q, n) = cone.sample(u);
            Some((q, n, Some(cone.pdf())))
        }
        LightShape::Triangle { p0, e1, e2 } => {
            let Some(triangle) = SphericalTriangle::new(p, [p0, p0 + e1, p0 + e2]) else {
                return fallback();
            };
            let w = triangle.sample(u);
            let n = e1.cross(e2);
            // The point where the ray p + t w meets the triangle's plane.
            let t = (p0 - p).dot(n) / w.dot(n);
            if t.is_nan() || t <= 0.0 || t.is_infinite() {
                return None;
            }
            Some((p + w * t, light.normal, Some(triangle.pdf())))
        }
        LightShape::Rectangle { .. } => match light.rectangle.as_ref().and_then(|r| r.seen_from(p))
        {
            Some(rect) => Some((rect.sample(u), light.normal, Some(rect.pdf()))),
            None => fallback(),
        },
        LightShape::Disk { .. } => fallback(),
    }
}

/// The solid-angle density of [`sample_solid_angle`] from `p`, or `None` where
/// it falls back to area sampling.
fn solid_angle_pdf(light: &AreaLight, p: Vec3) -> Option<Pdf<SolidAngle>> {
    match light.shape {
        LightShape::Sphere { center, radius } => {
            SphereCone::new(center, radius, p).map(|c| c.pdf())
        }
        LightShape::Triangle { p0, e1, e2 } => {
            SphericalTriangle::new(p, [p0, p0 + e1, p0 + e2]).map(|t| t.pdf())
        }
        LightShape::Rectangle { .. } => light
            .rectangle
            .as_ref()
            .map(|r| r.pdf_from(p))
            .filter(|pdf| pdf.is_positive()),
        LightShape::Disk { .. } => None,
    }
}

/// The cone of directions a sphere subtends from an outside point.
struct SphereCone {
    center: Vec3,
    radius: f32,
    frame: Frame,
    sin_theta_max: f32,
    cos_theta_max: f32,
}

impl SphereCone {
    /// `None` when `p` is inside (or on) the sphere: then area sampling applies.
    fn new(center: Vec3, radius: f32, p: Vec3) -> Option<Self> {
        let to_center = center - p;
        let d2 = to_center.length_squared();
        let sin2 = radius * radius / d2;
        // Inside, on, or within rounding of the surface (a shading point on
        // the inside of a flip_normals sphere light rounds either way): area
        // sampling. Cone sampling from a point on the sphere would return that
        // point itself and lose the sample.
        if sin2.is_nan() || sin2 >= 1.0 - 1e-4 {
            return None;
        }
        Some(Self {
            center,
            radius,
            frame: Frame::from_z(to_center / d2.sqrt()),
            sin_theta_max: sin2.sqrt(),
            // 1 − cos θmax computed as sin²/(1 + cos) would be steadier for tiny
            // cones; the cone warp handles that regime itself.
            cos_theta_max: (1.0 - sin2).sqrt(),
        })
    }

    fn pdf(&self) -> Pdf<SolidAngle> {
        warp::uniform_cone_pdf(Vec3::Z, self.cos_theta_max)
    }

    /// A direction uniform in the cone, and the nearest point of the sphere
    /// along it: with θ the angle to the axis, the normal there makes the angle
    /// α with −axis, cos α = sin²θ / sin θmax + cos θ √(1 − sin²θ / sin²θmax)
    /// (pbrt-v4 §6.2.4, from the law of cosines in the triangle p, c, q).
    fn sample(&self, u: Vec2) -> (Vec3, Vec3) {
        let w = warp::sample_uniform_cone(u, self.cos_theta_max);
        let sin2_theta = (w.x * w.x + w.y * w.y).min(self.sin_theta_max * self.sin_theta_max);
        let cos_theta = w.z;
        let ratio = sin2_theta / (self.sin_theta_max * self.sin_theta_max);
        let cos_alpha = sin2_theta / self.sin_theta_max + cos_theta * (1.0 - ratio).max(0.0).sqrt();
        let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
        let sin_theta = sin2_theta.sqrt();
        let (cos_phi, sin_phi) = if sin_theta > 0.0 {
            (w.x / sin_theta, w.y / sin_theta)
        } else {
            (1.0, 0.0)
        };
        let n_local = Vec3::new(sin_alpha * cos_phi, sin_alpha * sin_phi, -cos_alpha);
        let n = self.frame.to_world(n_local);
        (self.center + n * self.radius, n)
    }
}
