//! Geometry shared by every shape: rays and their prepared constants, boxes,
//! hit records, floating-point error bounds, and the robust spawning of
//! secondary rays off surfaces. The shapes themselves are in
//! [`crate::shape`].
//!
//! Conventions: everything is in world space; a ray is `origin + t·direction`
//! for `0 < t < t_max` with `t` in units of `direction` (not necessarily unit).

mod bounds;
mod hit;
mod offset;
mod ray;
pub(crate) mod rounding;

pub use bounds::Bounds3;
pub use hit::{Hit, PrimitiveHit};
pub use offset::{SHADOW_EPSILON, SpawnOrigins, offset_ray_origin, spawn_ray, spawn_ray_to};
pub use ray::Ray;
pub(crate) use ray::{PreparedRay, PreparedRays4, axes_of, axes4};
