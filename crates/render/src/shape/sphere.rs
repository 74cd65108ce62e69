//! Spheres: the ray/sphere quadratic solved without catastrophic
//! cancellation, the surface point from spherical coordinates, and sampling
//! by area and by the cone of directions the sphere subtends.
//!
//! Surface parameters `(b1, b2) = (φ/2π, θ/π)` with the world axes as the
//! sphere's frame: the outward unit normal is `(sinθ cosφ, sinθ sinφ, cosθ)`
//! (Mitsuba 3's `sphere` uv with an identity `to_world`).

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};
use sampling::Frame;
use sampling::pdf::{Pdf, SolidAngle};
use sampling::warp;

use super::{Prepared, ShapeKind, SolidAngleDraw, SolidAngleSample, SurfacePoint};
use crate::geometry::rounding::gamma;
use crate::geometry::{Bounds3, PreparedRay, PrimitiveHit};
use crate::scene::validate::check_finite;

/// The sphere `|p − center| = radius`; its front face is the outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius.
    pub radius: f32,
}

impl ShapeKind for Sphere {
    const NAME: &'static str = "sphere";

    /// The box `c ± r`.
    #[inline]
    fn bounds(&self) -> Bounds3 {
        Bounds3::around(self.center, Vec3::splat(self.radius.abs()))
    }

    #[inline]
    fn intersect(&self, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
        intersect(self.center, self.radius, ray, t_max)
    }

    /// The point `c + r·n` and its outward unit normal `n` at `(φ/2π, θ/π) =
    /// (b1, b2)`, which is also its uv: the point is on the sphere whatever
    /// the rounding of the hit distance.
    #[inline]
    fn surface_point(&self, b1: f32, b2: f32) -> SurfacePoint {
        let (sin_phi, cos_phi) = (TAU * b1).sin_cos();
        let (sin_theta, cos_theta) = (PI * b2).sin_cos();
        let normal = Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta);
        SurfacePoint {
            position: self.center + self.radius * normal,
            normal,
            uv: Vec2::new(b1, b2),
            // ∂p/∂u = 2π ∂p/∂φ.
            dpdu: Vec3::new(-sin_phi, cos_phi, 0.0) * (TAU * self.radius * sin_theta),
        }
    }

    /// 4π r².
    #[inline]
    fn area(&self) -> f32 {
        4.0 * PI * self.radius * self.radius
    }

    #[inline]
    fn flat_normal(&self) -> Option<Vec3> {
        None
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&[self.center], "centre")?;
        let radius = self.radius;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(format!("radius {radius} is not a positive number"));
        }
        Ok(())
    }

    #[inline(always)]
    fn sample_area(&self, u: Vec2, _prepared: &Prepared) -> (Vec3, Vec3) {
        let q = warp::sample_sphere_surface(u, self.center, self.radius);
        (q, (q - self.center) / self.radius)
    }

    /// The nearest point of the sphere along a direction uniform in the cone
    /// it subtends from `p`; by area from inside (or on) the sphere.
    #[inline(always)]
    fn sample_solid_angle(&self, p: Vec3, u: Vec2, _prepared: &Prepared) -> SolidAngleDraw {
        let Some(cone) = SphereCone::new(self.center, self.radius, p) else {
            return SolidAngleDraw::ByArea;
        };
        let (position, normal) = cone.sample(u);
        SolidAngleDraw::Sampled(SolidAngleSample {
            position,
            normal,
            pdf: cone.pdf(),
        })
    }

    #[inline]
    fn solid_angle_pdf(&self, p: Vec3, _prepared: &Prepared) -> Option<Pdf<SolidAngle>> {
        SphereCone::new(self.center, self.radius, p).map(|c| c.pdf())
    }
}

/// The nearest hit of `ray` on the sphere in `0 < t < t_max`.
#[inline]
fn intersect(center: Vec3, radius: f32, ray: &PreparedRay, t_max: f32) -> Option<PrimitiveHit> {
    // |f + t·d|² = r² with f = o − c: a·t² + 2b·t + c = 0.
    let f = ray.origin - center;
    let d = ray.direction;
    let a = d.length_squared();
    let b = f.dot(d);
    let c = f.length_squared() - radius * radius;
    // b² − a·c = a·(r − |l|)(r + |l|) with l = f − (b/a)·d the closest approach
    // to the centre: no cancellation between b² and a·c (Haines et al., Ray
    // Tracing Gems ch. 7; pbrt-v4 §6.8.3).
    let l = (f - (b / a) * d).length();
    let discriminant = a * (radius - l) * (radius + l);
    if discriminant < 0.0 {
        return None;
    }
    // q = −(b + sign(b)·√Δ); the roots are c/q and q/a (Press et al.,
    // Numerical Recipes, §5.6), neither a difference of near-equal numbers.
    let q = -(b + discriminant.sqrt().copysign(b));
    // c = |f|² − r² is exact to about γ₅(|f|² + r²) (f = o − c rounded, then
    // three squares and a difference), which moves the root c/q by that over
    // |q|: a root below this bound may truly lie at or behind the origin, as
    // when a ray leaves (or enters) the sphere from a point on it. It is
    // rejected, like pbrt-v4's interval test `t0.LowerBound() > 0` (§6.8.7).
    let bound = gamma(5) * (f.length_squared() + radius * radius) / q.abs();
    let (r0, r1) = (c / q, q / a);
    let (t0, t1) = if r0 <= r1 { (r0, r1) } else { (r1, r0) };
    let t = if t0 > bound { t0 } else { t1 };
    if !(t > bound && t < t_max) {
        return None;
    }
    // Spherical coordinates of the hit, φ ∈ [0, 2π), θ ∈ [0, π].
    let local = f + t * d;
    let mut phi = local.y.atan2(local.x);
    if phi < 0.0 {
        phi += TAU;
    }
    let cos_theta = (local.z / local.length()).clamp(-1.0, 1.0);
    Some(PrimitiveHit {
        t,
        b1: phi / TAU,
        b2: cos_theta.acos() / PI,
    })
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
