//! Geometry: rays, the closed set of primitives the acceleration structure
//! holds with their intersection tests, surface points reconstructed from hits,
//! and the robust spawning of secondary rays off surfaces.
//!
//! Conventions: everything is in world space; a ray is `origin + t·direction`
//! for `0 < t < t_max` with `t` in units of `direction` (not necessarily unit);
//! every intersection test reports the parameters `(b1, b2)` of its hit, from
//! which [`surface_point`] rebuilds the position without the rounding of
//! `origin + t·direction`.

mod bounds;
mod disk;
mod hit;
mod offset;
mod primitive;
mod ray;
mod rounding;
mod sphere;
mod surface;
mod triangle;

pub use bounds::Bounds3;
pub use hit::{Hit, PrimitiveHit};
pub use offset::{SHADOW_EPSILON, SpawnOrigins, offset_ray_origin, spawn_ray, spawn_ray_to};
pub use primitive::Primitive;
pub use ray::Ray;
pub(crate) use ray::{PreparedRay, PreparedRays4, axes_of, axes4};
pub(crate) use surface::triangle_surface_point;
pub use surface::{SurfacePoint, surface_point};
pub(crate) use triangle::{
    Hits4, Triangles4, intersect_lanes as intersect_triangle_lanes, normal as triangle_normal,
};
