//! Shapes: the one closed set of surfaces that scene descriptions, the
//! acceleration structure and area lights all speak of — triangles (of
//! meshes), parallelograms, spheres and disks. Each kind lives in its own
//! file and owns its bounds, ray intersection, surface point (position,
//! geometric normal, uv, ∂p/∂u), uniform area sampling and solid-angle
//! sampling with their densities; this module dispatches over the kinds.
//!
//! Conventions: everything is in world space; the front face of a shape is
//! the side its geometric normal points to (counter-clockwise triangles,
//! `edge_u × edge_v` for parallelograms and disks, outward for spheres).
//! Every intersection test reports the surface parameters `(b1, b2)` of its
//! hit, from which [`Shape::surface_point`] rebuilds the point without the
//! rounding of `origin + t·direction`: barycentric weights of `p1` and `p2`
//! for a triangle, `(u, v)` along the edges for a parallelogram, `(φ/2π,
//! θ/π)` in the world axes for a sphere, ellipse coordinates `(x, y)` for a
//! disk.
//!
//! A triangle mesh is a list of triangles with per-vertex data ([`mesh`]);
//! a parallelogram is traced as its two triangles ([`Parallelogram::triangles`])
//! and sampled as one light.

mod disk;
pub mod mesh;
mod parallelogram;
mod sphere;
mod triangle;

use glam::{Vec2, Vec3};
use sampling::pdf::{Area, Pdf, SolidAngle};

pub use disk::Disk;
pub use mesh::TriangleMesh;
pub use parallelogram::Parallelogram;
pub use sphere::Sphere;
pub use triangle::Triangle;
pub(crate) use triangle::{Hits4, Triangles4, intersect_lanes as intersect_triangle_lanes};

use crate::geometry::{Bounds3, PreparedRay, PrimitiveHit, Ray};
use crate::scene::validate::check_finite;

/// A world-space surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A triangle (of a mesh).
    Triangle(Triangle),
    /// A parallelogram (Mitsuba's `rectangle`).
    Parallelogram(Parallelogram),
    /// A sphere.
    Sphere(Sphere),
    /// An ellipse (Mitsuba's `disk`).
    Disk(Disk),
}

/// A point on a shape's surface, rebuilt from the surface parameters of a hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// World position: accurate to a few ulps of the shape's coordinates,
    /// whatever the length of the ray that found it.
    pub position: Vec3,
    /// Unit geometric normal on the front side.
    pub normal: Vec3,
    /// The shape's own texture coordinates (Mitsuba's parameterisation of
    /// each shape; a mesh's vertex uvs replace a triangle's).
    pub uv: Vec2,
    /// ∂p/∂u of that parameterisation (a tangent; not unit).
    pub dpdu: Vec3,
}

/// A point drawn uniformly on a shape's surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaSample {
    /// The point.
    pub position: Vec3,
    /// Unit front normal there.
    pub normal: Vec3,
    /// Its density, 1 / area.
    pub pdf: Pdf<Area>,
}

/// A point sampled on a shape as seen from a shading point, by the measure
/// its density is in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShapeSample {
    /// Drawn by solid angle.
    SolidAngle(SolidAngleSample),
    /// Drawn by area (where solid-angle sampling does not apply).
    Area(AreaSample),
}

/// A point of a shape reached by a direction drawn uniformly in the solid
/// angle the shape subtends from a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidAngleSample {
    /// The point on the shape.
    pub position: Vec3,
    /// Unit front normal there.
    pub normal: Vec3,
    /// The density of the direction towards it.
    pub pdf: Pdf<SolidAngle>,
}

impl Shape {
    /// The kind's name (Mitsuba's, `rectangle` for a parallelogram).
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::Triangle(_) => "triangle",
            Self::Parallelogram(_) => "rectangle",
            Self::Sphere(_) => "sphere",
            Self::Disk(_) => "disk",
        }
    }

    /// A box that holds the shape.
    #[inline]
    pub fn bounds(&self) -> Bounds3 {
        match self {
            Self::Triangle(t) => t.bounds(),
            Self::Parallelogram(p) => p.bounds(),
            Self::Sphere(s) => s.bounds(),
            Self::Disk(d) => d.bounds(),
        }
    }

    /// The nearest hit of `ray` on the shape in `0 < t < ray.t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<PrimitiveHit> {
        self.intersect_prepared(&PreparedRay::new(ray), ray.t_max)
    }

    /// [`Shape::intersect`] for a prepared ray and a bound `t_max`.
    #[inline]
    pub(crate) fn intersect_prepared(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
        match self {
            Self::Triangle(t) => t.intersect(ray, t_max),
            Self::Parallelogram(p) => p.intersect(ray, t_max),
            Self::Sphere(s) => s.intersect(ray, t_max),
            Self::Disk(d) => d.intersect(ray, t_max),
        }
    }

    /// The surface point at the surface parameters `(b1, b2)` of a hit.
    #[inline]
    pub fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint {
        match self {
            Self::Triangle(t) => t.surface_point(b1, b2, t.normal()),
            Self::Parallelogram(p) => p.surface_point(b1, b2),
            Self::Sphere(s) => s.surface_point(b1, b2),
            Self::Disk(d) => d.surface_point(b1, b2),
        }
    }

    /// Surface area.
    #[inline]
    pub fn area(&self) -> f32 {
        match self {
            Self::Triangle(t) => t.area(),
            Self::Parallelogram(p) => p.area(),
            Self::Sphere(s) => s.area(),
            Self::Disk(d) => d.area(),
        }
    }

    /// The unit front normal of a flat shape; `None` for a sphere, whose
    /// normal depends on the point.
    #[inline]
    pub fn flat_normal(&self) -> Option<Vec3> {
        match self {
            Self::Triangle(t) => Some(t.normal()),
            Self::Parallelogram(p) => Some(p.normal()),
            Self::Disk(d) => Some(d.normal()),
            Self::Sphere(_) => None,
        }
    }

    /// Whether the shape can be rendered: finite numbers, and a surface that
    /// is not flat to a line or a point; the error says what is wrong.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Self::Triangle(t) => {
                check_finite(&t.vertices, "vertex")?;
                check_spans(
                    t.vertices[1] - t.vertices[0],
                    t.vertices[2] - t.vertices[0],
                    "triangle",
                )
            }
            Self::Parallelogram(p) => {
                check_finite(&[p.corner, p.edge_u, p.edge_v], "point")?;
                check_spans(p.edge_u, p.edge_v, "rectangle")
            }
            Self::Disk(d) => {
                check_finite(&[d.center, d.axis_u, d.axis_v], "point")?;
                check_spans(d.axis_u, d.axis_v, "disk")
            }
            Self::Sphere(s) => {
                check_finite(&[s.center], "centre")?;
                let radius = s.radius;
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(format!("radius {radius} is not a positive number"));
                }
                Ok(())
            }
        }
    }

    /// The centroid of a polygon and its area along its unit normal, `A n̂`:
    /// enough to approximate the solid angle it subtends from afar
    /// (`A |n̂ · ŵ| / d²`); `None` for curved shapes and disks.
    pub fn centroid_and_area_normal(&self) -> Option<(Vec3, Vec3)> {
        match self {
            Self::Triangle(t) => Some(t.centroid_and_area_normal()),
            Self::Parallelogram(p) => Some(p.centroid_and_area_normal()),
            Self::Sphere(_) | Self::Disk(_) => None,
        }
    }
}

/// Two edges that span a surface (not parallel, not zero).
fn check_spans(u: Vec3, v: Vec3, what: &str) -> Result<(), String> {
    if u.cross(v).length_squared() > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "the {what} is flat: its two edges are parallel or zero"
        ))
    }
}

/// A shape prepared to be sampled from many shading points (an area
/// light's surface): what every sample shares, computed once — the area
/// density, a flat shape's unit normal, a rectangle's solid-angle set-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeSampler {
    shape: Shape,
    /// `1 / area`.
    inverse_area: f32,
    /// The unit front normal of a flat shape (zero for a sphere).
    normal: Vec3,
    /// A rectangle's solid-angle set-up that does not depend on the shading
    /// point (`None` for other shapes and for parallelograms that are not
    /// rectangles, which fall back to area sampling).
    rectangle: Option<sampling::warp::Rectangle>,
}

impl ShapeSampler {
    /// `shape` with its sampling set-up.
    pub fn new(shape: Shape) -> Self {
        let rectangle = match shape {
            Shape::Parallelogram(p) => p.spherical_rectangle(),
            _ => None,
        };
        Self {
            shape,
            inverse_area: 1.0 / shape.area(),
            normal: shape.flat_normal().unwrap_or(Vec3::ZERO),
            rectangle,
        }
    }

    /// The shape.
    #[inline]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The uniform density on the surface, `1 / area`.
    #[inline]
    pub fn area_pdf(&self) -> Pdf<Area> {
        Pdf::new(self.inverse_area)
    }

    /// A point uniform on the surface (by area) from `u`. Always inlined (into
    /// the light's sampling): as a call it cost about 40 instructions per
    /// light sample, the match and the returned pair going through memory.
    #[inline(always)]
    pub fn sample_area(&self, u: Vec2) -> AreaSample {
        let (position, normal) = match self.shape {
            Shape::Triangle(t) => (t.sample_point(u), self.normal),
            Shape::Parallelogram(p) => (p.sample_point(u), self.normal),
            Shape::Disk(d) => (d.sample_point(u), self.normal),
            Shape::Sphere(s) => s.sample_area(u),
        };
        AreaSample {
            position,
            normal,
            pdf: self.area_pdf(),
        }
    }

    /// A point reached by a direction uniform in the solid angle the shape
    /// subtends from `p` (the cone of a sphere, the spherical triangle or
    /// rectangle), or where that does not apply from `p` (inside a sphere, a
    /// degenerate spherical polygon, a disk, a parallelogram that is not a
    /// rectangle) a point uniform by area: the sample's density says which.
    /// `None` when the direction misses the shape after rounding (the sample
    /// is lost). Always inlined: out of line it kept the light's sampling out
    /// of line too, and the callers spilled around both calls
    /// (docs/performance.md).
    #[inline(always)]
    pub fn sample_solid_angle(&self, p: Vec3, u: Vec2) -> Option<ShapeSample> {
        let by_area = || Some(ShapeSample::Area(self.sample_area(u)));
        match self.shape {
            Shape::Sphere(s) => match s.sample_solid_angle(p, u) {
                Some(sample) => Some(ShapeSample::SolidAngle(sample)),
                None => by_area(),
            },
            Shape::Triangle(t) => match t.spherical_from(p) {
                Some(spherical) => {
                    let w = spherical.sample(u);
                    Some(ShapeSample::SolidAngle(SolidAngleSample {
                        position: t.plane_hit(p, w)?,
                        normal: self.normal,
                        pdf: spherical.pdf(),
                    }))
                }
                None => by_area(),
            },
            Shape::Parallelogram(_) => match self.rectangle.as_ref().and_then(|r| r.seen_from(p)) {
                Some(rectangle) => Some(ShapeSample::SolidAngle(SolidAngleSample {
                    position: rectangle.sample(u),
                    normal: self.normal,
                    pdf: rectangle.pdf(),
                })),
                None => by_area(),
            },
            Shape::Disk(_) => by_area(),
        }
    }

    /// The density of [`ShapeSampler::sample_solid_angle`] from `p`, or
    /// `None` where it falls back to area sampling.
    #[inline]
    pub fn solid_angle_pdf(&self, p: Vec3) -> Option<Pdf<SolidAngle>> {
        match self.shape {
            Shape::Sphere(s) => s.solid_angle_pdf(p),
            Shape::Triangle(t) => t.spherical_from(p).map(|s| s.pdf()),
            Shape::Parallelogram(_) => self
                .rectangle
                .as_ref()
                .map(|r| r.pdf_from(p))
                .filter(|pdf| pdf.is_positive()),
            Shape::Disk(_) => None,
        }
    }
}
