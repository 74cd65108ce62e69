//! Shapes: the one closed set of surfaces that scene descriptions, the
//! acceleration structure and area lights all speak of — triangles (of
//! meshes), parallelograms, spheres, disks and cylinders. Each kind lives in its own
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
//! disk, `(φ/2π, z/L)` around and along the axis for a cylinder.
//!
//! A triangle mesh is a list of triangles with per-vertex data ([`mesh`]);
//! a parallelogram is traced as its two triangles ([`Parallelogram::triangles`])
//! and sampled as one light.
//!
//! Adding a kind: a file with its struct implementing [`ShapeKind`], a
//! variant of [`Shape`], and its arm in `each_shape!`.

mod cylinder;
mod disk;
pub mod mesh;
mod parallelogram;
mod sphere;
mod triangle;

use glam::{Vec2, Vec3};
use sampling::pdf::{Area, Pdf, SolidAngle};

pub use cylinder::Cylinder;
pub use disk::Disk;
pub use mesh::TriangleMesh;
pub use parallelogram::Parallelogram;
pub use sphere::Sphere;
pub use triangle::Triangle;
pub(crate) use triangle::{Hits4, Triangles4, intersect_lanes as intersect_triangle_lanes};

use crate::geometry::{Bounds3, PreparedRay, PrimitiveHit, Ray};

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
    /// An open tube (Mitsuba's `cylinder`).
    Cylinder(Cylinder),
}

// Every kind fits in nine numbers: the BVH's primitive list holds 2 M of them
// at the 2 M-triangle scale (docs/performance.md).
const _: () = assert!(std::mem::size_of::<Shape>() == 40);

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

/// What a kind's solid-angle sampling from a point gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SolidAngleDraw {
    /// A point and the density of the direction to it.
    Sampled(SolidAngleSample),
    /// The direction missed the shape after rounding: the sample is lost.
    Lost,
    /// Solid-angle sampling does not apply from that point (inside a
    /// sphere, a degenerate spherical polygon, no method for the kind):
    /// sample by area instead.
    ByArea,
}

/// What sampling a shape from any shading point shares, computed once per
/// light ([`ShapeKind::prepare`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Prepared {
    /// The unit front normal of a flat shape (zero for a curved one).
    pub(crate) normal: Vec3,
    /// A rectangle's solid-angle set-up (Ureña et al. 2013), which does not
    /// depend on the shading point.
    pub(crate) rectangle: Option<sampling::warp::Rectangle>,
}

/// What every kind of shape provides, each in its own file: geometry for the
/// acceleration structure and for shading, and sampling for area lights. The
/// methods with a default are the ones a kind may do without (a kind without
/// solid-angle sampling is sampled by area).
pub(crate) trait ShapeKind {
    /// The kind's name in scene files (Mitsuba's plugin name).
    const NAME: &'static str;

    /// A box that holds the shape.
    fn bounds(&self) -> Bounds3;

    /// The nearest hit of `ray` in `0 < t < t_max`, with its surface parameters.
    fn intersect(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit>;

    /// The surface point at the surface parameters `(b1, b2)` of a hit.
    fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint;

    /// Surface area.
    fn area(&self) -> f32;

    /// The unit front normal of a flat shape; `None` for a curved one.
    fn flat_normal(&self) -> Option<Vec3>;

    /// Finite numbers and a surface not flattened to a line or a point; the
    /// error says what is wrong.
    fn check(&self) -> Result<(), String>;

    /// A point uniform on the surface (by area) from `u`, and its unit front
    /// normal (a flat shape's is `prepared.normal`).
    fn sample_area(&self, u: Vec2, prepared: &Prepared) -> (Vec3, Vec3);

    /// What sampling from many points shares.
    fn prepare(&self) -> Prepared {
        Prepared {
            normal: self.flat_normal().unwrap_or(Vec3::ZERO),
            rectangle: None,
        }
    }

    /// A point reached by a direction uniform in the solid angle the shape
    /// subtends from `p`.
    fn sample_solid_angle(&self, _p: Vec3, _u: Vec2, _prepared: &Prepared) -> SolidAngleDraw {
        SolidAngleDraw::ByArea
    }

    /// The density of [`ShapeKind::sample_solid_angle`] from `p`; `None`
    /// where it samples by area.
    fn solid_angle_pdf(&self, _p: Vec3, _prepared: &Prepared) -> Option<Pdf<SolidAngle>> {
        None
    }

    /// The centroid of a polygon and its area along its unit normal, `A n̂`:
    /// enough to approximate the solid angle it subtends from afar
    /// (`A |n̂ · ŵ| / d²`); `None` for curved shapes and disks.
    fn centroid_and_area_normal(&self) -> Option<(Vec3, Vec3)> {
        None
    }
}

/// `$body` for the kind of shape `$shape` holds, bound to `$kind`: the one
/// place that lists the kinds.
macro_rules! each_shape {
    ($shape:expr, $kind:ident => $body:expr) => {
        match $shape {
            Shape::Triangle($kind) => $body,
            Shape::Parallelogram($kind) => $body,
            Shape::Sphere($kind) => $body,
            Shape::Disk($kind) => $body,
            Shape::Cylinder($kind) => $body,
        }
    };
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
    /// The kind's name (Mitsuba's plugin name: `rectangle` for a parallelogram).
    pub fn kind_name(&self) -> &'static str {
        fn name<K: ShapeKind>(_: &K) -> &'static str {
            K::NAME
        }
        each_shape!(self, kind => name(kind))
    }

    /// A box that holds the shape.
    #[inline]
    pub fn bounds(&self) -> Bounds3 {
        each_shape!(self, kind => kind.bounds())
    }

    /// The nearest hit of `ray` on the shape in `0 < t < ray.t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<PrimitiveHit> {
        self.intersect_prepared(&PreparedRay::new(ray), ray.t_max)
    }

    /// [`Shape::intersect`] for a prepared ray and a bound `t_max`.
    #[inline]
    pub(crate) fn intersect_prepared(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
        each_shape!(self, kind => kind.intersect(ray, t_max))
    }

    /// The surface point at the surface parameters `(b1, b2)` of a hit.
    #[inline]
    pub fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint {
        each_shape!(self, kind => kind.surface_point(b1, b2))
    }

    /// Surface area.
    #[inline]
    pub fn area(&self) -> f32 {
        each_shape!(self, kind => kind.area())
    }

    /// The unit front normal of a flat shape; `None` for a curved one, whose
    /// normal depends on the point.
    #[inline]
    pub fn flat_normal(&self) -> Option<Vec3> {
        each_shape!(self, kind => kind.flat_normal())
    }

    /// Whether the shape can be rendered: finite numbers, and a surface that
    /// is not flat to a line or a point; the error says what is wrong.
    pub fn check(&self) -> Result<(), String> {
        each_shape!(self, kind => kind.check())
    }

    /// The centroid of a polygon and `A n̂` ([`ShapeKind::centroid_and_area_normal`]).
    pub fn centroid_and_area_normal(&self) -> Option<(Vec3, Vec3)> {
        each_shape!(self, kind => kind.centroid_and_area_normal())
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
    prepared: Prepared,
}

impl ShapeSampler {
    /// `shape` with its sampling set-up.
    pub fn new(shape: Shape) -> Self {
        Self {
            shape,
            inverse_area: 1.0 / shape.area(),
            prepared: each_shape!(&shape, kind => kind.prepare()),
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
        let (position, normal) =
            each_shape!(&self.shape, kind => kind.sample_area(u, &self.prepared));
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
        match each_shape!(&self.shape, kind => kind.sample_solid_angle(p, u, &self.prepared)) {
            SolidAngleDraw::Sampled(sample) => Some(ShapeSample::SolidAngle(sample)),
            SolidAngleDraw::Lost => None,
            SolidAngleDraw::ByArea => Some(ShapeSample::Area(self.sample_area(u))),
        }
    }

    /// The density of [`ShapeSampler::sample_solid_angle`] from `p`, or
    /// `None` where it falls back to area sampling.
    #[inline]
    pub fn solid_angle_pdf(&self, p: Vec3) -> Option<Pdf<SolidAngle>> {
        each_shape!(&self.shape, kind => kind.solid_angle_pdf(p, &self.prepared))
    }
}
