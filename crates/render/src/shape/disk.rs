//! Disks (ellipses): `center + x·axis_u + y·axis_v` for `x² + y² ≤ 1`, hit as
//! the plane of the axes followed by the inverse of the 2×2 axis map, and
//! sampled by area through the concentric map.
//!
//! Surface parameters `(b1, b2) = (x, y)`; the normal is along
//! `axis_u × axis_v`, which is the front face. Its uv is Mitsuba's polar one,
//! `(r, φ/2π)` with `(x, y) = r (cos φ, sin φ)`.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};
use sampling::warp;

use super::{Prepared, ShapeKind, SurfacePoint, check_spans};
use crate::geometry::rounding::gamma;
use crate::geometry::{Bounds3, PreparedRay, PrimitiveHit};
use crate::scene::validate::check_finite;

/// The ellipse `center + x·axis_u + y·axis_v`, `x² + y² ≤ 1`; its front face
/// is the one `axis_u × axis_v` points out of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    /// Centre.
    pub center: Vec3,
    /// Semi-axis of the local x coordinate.
    pub axis_u: Vec3,
    /// Semi-axis of the local y coordinate.
    pub axis_v: Vec3,
}

impl Disk {
    /// Unit normal along `u × v` (zero for a degenerate disk).
    #[inline]
    pub fn normal(&self) -> Vec3 {
        self.axis_u.cross(self.axis_v).normalize_or_zero()
    }
}

impl ShapeKind for Disk {
    const NAME: &'static str = "disk";

    /// The exact box of the ellipse, `c ± (√(u_i² + v_i²))_i` (the extreme of
    /// `u_i cos s + v_i sin s`).
    #[inline]
    fn bounds(&self) -> Bounds3 {
        let (u, v) = (self.axis_u, self.axis_v);
        Bounds3::around(self.center, (u * u + v * v).sqrt())
    }

    #[inline]
    fn intersect(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
        intersect(self.center, self.axis_u, self.axis_v, ray, t_max)
    }

    /// The surface point at ellipse coordinates `(x, y) = (b1, b2)`.
    #[inline]
    fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint {
        let r = (b1 * b1 + b2 * b2).sqrt();
        let mut v = b2.atan2(b1) / TAU;
        if v < 0.0 {
            v += 1.0;
        }
        let (cos_phi, sin_phi) = if r > 0.0 {
            (b1 / r, b2 / r)
        } else {
            (1.0, 0.0)
        };
        SurfacePoint {
            position: self.center + b1 * self.axis_u + b2 * self.axis_v,
            normal: self.normal(),
            uv: Vec2::new(r, v),
            dpdu: cos_phi * self.axis_u + sin_phi * self.axis_v,
        }
    }

    /// π |u × v|.
    #[inline]
    fn area(&self) -> f32 {
        PI * self.axis_u.cross(self.axis_v).length()
    }

    #[inline]
    fn flat_normal(&self) -> Option<Vec3> {
        Some(self.normal())
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&[self.center, self.axis_u, self.axis_v], "point")?;
        check_spans(self.axis_u, self.axis_v, "disk")
    }

    /// Through the concentric map.
    #[inline(always)]
    fn sample_area(&self, u: Vec2, prepared: &Prepared) -> (Vec3, Vec3) {
        let d = warp::sample_concentric_disk(u);
        (
            self.center + self.axis_u * d.x + self.axis_v * d.y,
            prepared.normal,
        )
    }
}

/// The hit of `ray` on the disk in `0 < t < t_max`.
#[inline]
fn intersect(
    center: Vec3,
    axis_u: Vec3,
    axis_v: Vec3,
    ray: &PreparedRay,
    t_max: f32,
) -> Option<PrimitiveHit> {
    // Plane n·(p − c) = 0 with n = u × v: t = n·(c − o) / n·d.
    let n = axis_u.cross(axis_v);
    let f = ray.origin - center;
    let n_dot_d = n.dot(ray.direction);
    let t = -n.dot(f) / n_dot_d;
    // n·f is exact to about γ₇ Σ|nᵢ fᵢ| (f = o − c and n rounded, then the dot
    // product): a t below that bound over |n·d| may truly be at or behind the
    // origin, as for a ray leaving the disk from a point on it; reject it.
    let bound = gamma(7) * n.abs().dot(f.abs()) / n_dot_d.abs();
    if !(t > bound && t < t_max) {
        return None;
    }
    // q = x·u + y·v is inverted by the dual basis of (u, v) in the plane:
    // x = q·(v × n)/|n|², y = q·(n × u)/|n|², since u·(v × n) = v·(n × u) = |n|².
    let q = f + t * ray.direction;
    let inv_n2 = 1.0 / n.length_squared();
    let x = q.dot(axis_v.cross(n)) * inv_n2;
    let y = q.dot(n.cross(axis_u)) * inv_n2;
    if x * x + y * y > 1.0 {
        return None;
    }
    Some(PrimitiveHit { t, b1: x, b2: y })
}
