//! Cylinders (Mitsuba's `cylinder`): the open tube of radius `r` around the
//! segment from `base` to `base + axis`, without caps. Hit by the quadratic
//! of the ray's projection onto the plane across the axis, solved as the
//! sphere's is (no catastrophic cancellation); sampled by area.
//!
//! Surface parameters `(b1, b2) = (φ/2π, z/L)`: `φ` the angle from `radial`
//! towards `axis × radial`, `z` the distance along the axis from `base`, `L`
//! the length — which is also Mitsuba's uv. The front face is the outside.

use std::f32::consts::TAU;

use glam::{Vec2, Vec3};

use super::{Prepared, ShapeKind, SurfacePoint};
use crate::geometry::rounding::gamma;
use crate::geometry::{Bounds3, PreparedRay, PrimitiveHit};
use crate::scene::validate::check_finite;

/// The tube `base + z·axis/L + cos φ · radial + sin φ · (axis/L × radial)`
/// for `0 ≤ z ≤ L = |axis|`; `radial` is across the axis and as long as the
/// radius. Nine numbers, so that a [`super::Shape`] stays as small as a
/// triangle's. Its front face is the outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// The centre of the end circle at `z = 0` (Mitsuba's `p0`).
    pub base: Vec3,
    /// From `base` to the centre of the other end circle (`p1 − p0`).
    pub axis: Vec3,
    /// From the axis to the point of `φ = 0`: across the axis, of length
    /// the radius.
    pub radial: Vec3,
}

impl Cylinder {
    /// Radius.
    #[inline]
    pub fn radius(&self) -> f32 {
        self.radial.length()
    }

    /// The right-handed orthonormal frame `(x, y, z)`: `x` along `radial`,
    /// `z` along the axis.
    #[inline]
    fn frame(&self) -> (Vec3, Vec3, Vec3) {
        let z = self.axis.normalize_or_zero();
        let x = self.radial.normalize_or_zero();
        (x, z.cross(x), z)
    }

    /// The outward unit normal and the unit tangent of growing `φ` at
    /// `φ = 2π·b1`.
    #[inline]
    fn radial_at(&self, b1: f32) -> (Vec3, Vec3) {
        let (x, y, _) = self.frame();
        let (sin_phi, cos_phi) = (TAU * b1).sin_cos();
        (cos_phi * x + sin_phi * y, -sin_phi * x + cos_phi * y)
    }
}

impl ShapeKind for Cylinder {
    const NAME: &'static str = "cylinder";

    /// The box of the two end circles: a circle of radius `r` across the
    /// unit axis `a` reaches `r √(1 − a_i²)` along world axis `i`.
    #[inline]
    fn bounds(&self) -> Bounds3 {
        let a = self.axis.normalize_or_zero();
        let extent = (Vec3::ONE - a * a).max(Vec3::ZERO).sqrt() * self.radius();
        Bounds3::around(self.base, extent).union(Bounds3::around(self.base + self.axis, extent))
    }

    #[inline]
    fn intersect(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
        intersect(self, ray, t_max)
    }

    /// The point at `(φ/2π, z/L) = (b1, b2)`: on the tube whatever the
    /// rounding of the hit distance.
    #[inline]
    fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint {
        let (normal, tangent) = self.radial_at(b1);
        let radius = self.radius();
        SurfacePoint {
            position: self.base + b2 * self.axis + radius * normal,
            normal,
            uv: Vec2::new(b1, b2),
            // ∂p/∂u = 2π ∂p/∂φ.
            dpdu: tangent * (TAU * radius),
        }
    }

    /// 2π r L.
    #[inline]
    fn area(&self) -> f32 {
        TAU * self.radius() * self.axis.length()
    }

    #[inline]
    fn flat_normal(&self) -> Option<Vec3> {
        None
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&[self.base, self.axis, self.radial], "point")?;
        let radius = self.radius();
        if !(radius.is_finite() && radius > 0.0) {
            return Err(format!("radius {radius} is not a positive number"));
        }
        if self.axis.length_squared() <= 0.0 {
            return Err("the cylinder has no length: p0 = p1".into());
        }
        if self.axis.dot(self.radial).abs() > 1e-4 * self.axis.length() * radius {
            return Err("the radial vector is not across the axis".into());
        }
        Ok(())
    }

    /// `z = L·u.x`, `φ = 2π u.y` (Mitsuba's map): uniform by area, since
    /// the tube unrolls to a rectangle.
    #[inline(always)]
    fn sample_area(&self, u: Vec2, _prepared: &Prepared) -> (Vec3, Vec3) {
        let (normal, _) = self.radial_at(u.y);
        (self.base + u.x * self.axis + self.radius() * normal, normal)
    }
}

/// The nearest hit of `ray` on the tube in `0 < t < t_max`.
#[inline]
fn intersect(cylinder: &Cylinder, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
    let (radial_x, radial_y, axis_direction) = cylinder.frame();
    let length = cylinder.axis.length();
    let radius = cylinder.radius();
    // The ray in the cylinder's frame: |(fx, fy) + t·(dx, dy)|² = r², a
    // quadratic a·t² + 2b·t + c = 0 in the plane across the axis.
    let f = ray.origin - cylinder.base;
    let d = ray.direction;
    let (fx, fy) = (f.dot(radial_x), f.dot(radial_y));
    let (dx, dy) = (d.dot(radial_x), d.dot(radial_y));
    let a = dx * dx + dy * dy;
    if a.is_nan() || a <= 0.0 {
        // Along the axis: the ray runs inside the tube or outside it.
        return None;
    }
    let b = fx * dx + fy * dy;
    let c = fx * fx + fy * fy - radius * radius;
    // b² − a·c = a·(r − l)(r + l), l the closest approach to the axis in the
    // plane (as the sphere's test: no cancellation between b² and a·c).
    let (lx, ly) = (fx - (b / a) * dx, fy - (b / a) * dy);
    let l = (lx * lx + ly * ly).sqrt();
    let discriminant = a * (radius - l) * (radius + l);
    if discriminant < 0.0 {
        return None;
    }
    let q = -(b + discriminant.sqrt().copysign(b));
    // c is exact to about γ₇ of |f_xy|² + r² plus the error of projecting f
    // (γ₃ |f|₁ per coordinate, times 2|f_xy|): a root below that bound over
    // |q| may truly be at or behind the origin (a ray leaving the tube from a
    // point on it), and is rejected.
    let projection = 2.0 * (fx.abs() + fy.abs()) * f.abs().element_sum();
    let bound = gamma(7) * (fx * fx + fy * fy + radius * radius + projection) / q.abs();
    let (r0, r1) = (c / q, q / a);
    let (t0, t1) = if r0 <= r1 { (r0, r1) } else { (r1, r0) };
    let fz = f.dot(axis_direction);
    let dz = d.dot(axis_direction);
    let z_at = |t: f32| fz + t * dz;
    let on_tube = |t: f32| t > bound && t < t_max && (0.0..=length).contains(&z_at(t));
    let t = if on_tube(t0) {
        t0
    } else if on_tube(t1) {
        t1
    } else {
        return None;
    };
    let mut phi = (fy + t * dy).atan2(fx + t * dx);
    if phi < 0.0 {
        phi += TAU;
    }
    Some(PrimitiveHit {
        t,
        b1: (phi / TAU).min(1.0 - f32::EPSILON / 2.0),
        b2: (z_at(t) / length).clamp(0.0, 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Ray;

    fn unit() -> Cylinder {
        Cylinder {
            base: Vec3::new(1.0, 2.0, 3.0),
            axis: Vec3::new(0.0, 0.0, 2.0),
            radial: Vec3::new(0.5, 0.0, 0.0),
        }
    }

    fn hit(c: &Cylinder, origin: Vec3, direction: Vec3) -> Option<PrimitiveHit> {
        let ray = Ray::new(origin, direction);
        c.intersect(&PreparedRay::new(&ray), f32::INFINITY)
    }

    #[test]
    fn a_ray_across_the_axis_hits_the_near_side_then_from_inside_the_far_side() {
        let c = unit();
        let h = hit(&c, Vec3::new(-2.0, 2.0, 4.0), Vec3::X).expect("hits");
        assert!((h.t - 2.5).abs() < 1e-5, "t = {}", h.t);
        let p = c.surface_point(h.b1, h.b2);
        assert!((p.position - Vec3::new(0.5, 2.0, 4.0)).length() < 1e-5);
        assert!((p.normal - Vec3::NEG_X).length() < 1e-5);
        assert!((h.b1 - 0.5).abs() < 1e-6 && (h.b2 - 0.5).abs() < 1e-6);
        // From the axis outwards: the one hit is the far wall, seen from inside.
        let h = hit(&c, Vec3::new(1.0, 2.0, 3.5), Vec3::Y).expect("hits from inside");
        assert!((h.t - 0.5).abs() < 1e-6);
        assert!((c.surface_point(h.b1, h.b2).normal - Vec3::Y).length() < 1e-5);
    }

    #[test]
    fn the_tube_is_open_and_ends_at_its_length() {
        let c = unit();
        // Down the axis: no caps.
        assert!(hit(&c, Vec3::new(1.0, 2.0, -5.0), Vec3::Z).is_none());
        // Beside the tube, beyond its ends.
        assert!(hit(&c, Vec3::new(-2.0, 2.0, 5.5), Vec3::X).is_none());
        assert!(hit(&c, Vec3::new(-2.0, 2.0, 2.5), Vec3::X).is_none());
        // Slanted through the open end: enters at the top, leaves through the wall.
        let h = hit(&c, Vec3::new(1.0, 2.0, 6.0), Vec3::new(0.25, 0.0, -1.0)).expect("hits");
        let p = c.surface_point(h.b1, h.b2);
        assert!((p.position.z - 4.0).abs() < 1e-4, "{p:?}");
        assert!((p.normal - Vec3::X).length() < 1e-4);
    }

    #[test]
    fn a_ray_leaving_the_surface_does_not_hit_it_again() {
        let c = unit();
        for i in 0..64 {
            let b = (i as f32 + 0.5) / 64.0;
            let p = c.surface_point(b, 0.3);
            assert!(hit(&c, p.position, p.normal).is_none(), "b1 = {b}");
        }
    }

    /// χ² of the area sampler (through [`crate::shape::ShapeSampler`], as
    /// lights use it): mapped back to `(φ/2π, z/L)`, where the area density
    /// `1/A` is the uniform density on the unit square (dA = r dφ dz), on a
    /// tilted tube so that the frame is exercised too.
    #[test]
    fn area_samples_are_uniform_by_area() {
        use crate::shape::{Shape, ShapeSampler};
        use sampling::gof::{ChiSquareConfig, RectGrid, chi_square_rect};
        let c = Cylinder {
            base: Vec3::new(0.5, -1.0, 2.0),
            axis: Vec3::new(1.0, 2.0, 2.0),
            radial: Vec3::new(2.0, -1.0, 0.0).normalize() * 0.7,
        };
        let sampler = ShapeSampler::new(Shape::Cylinder(c));
        assert!((sampler.area_pdf().value() * c.area() - 1.0).abs() < 1e-6);
        let (x, y, z) = c.frame();
        let outcome = chi_square_rect(
            |u| {
                let q = sampler.sample_area(u).position - c.base;
                let phi = q.dot(y).atan2(q.dot(x)).rem_euclid(TAU);
                Vec2::new(phi / TAU, q.dot(z) / c.axis.length())
            },
            |_| 1.0,
            &RectGrid::unit(16, 16),
            &ChiSquareConfig {
                samples: 200_000,
                seed: 3,
            },
        );
        assert!(outcome.passes(0.01), "{outcome:?}");
    }

    #[test]
    fn area_samples_lie_on_the_tube_and_bounds_hold_them() {
        let c = Cylinder {
            base: Vec3::new(0.5, -1.0, 2.0),
            axis: Vec3::new(1.0, 2.0, 2.0),
            radial: Vec3::new(2.0, -1.0, 0.0).normalize() * 0.7,
        };
        assert!(c.check().is_ok());
        assert!((c.area() - TAU * 0.7 * 3.0).abs() < 1e-5);
        let bounds = c.bounds();
        let prepared = c.prepare();
        let a = c.axis / 3.0;
        for i in 0..16 {
            for j in 0..16 {
                let u = Vec2::new((i as f32 + 0.5) / 16.0, (j as f32 + 0.5) / 16.0);
                let (p, n) = c.sample_area(u, &prepared);
                let from_axis = (p - c.base) - (p - c.base).dot(a) * a;
                assert!((from_axis.length() - 0.7).abs() < 1e-5);
                assert!((n - from_axis / 0.7).length() < 1e-4);
                let inside = p.cmpge(bounds.min - 1e-5).all() && p.cmple(bounds.max + 1e-5).all();
                assert!(inside, "{p:?} outside {bounds:?}");
            }
        }
    }
}
