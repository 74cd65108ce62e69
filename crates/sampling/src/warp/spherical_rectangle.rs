//! Solid-angle sampling of rectangles: the area-preserving parametrization of
//! spherical rectangles of Ureña, Fajardo and King 2013, its inverse and its
//! density.
//!
//! # The parametrization
//!
//! In the rectangle's frame seen from `p` (axes `x ∥ ex`, `y ∥ ey`, `z` their
//! normal turned so that the plane lies at `z0 < 0`), the rectangle is
//! `[x0, x1] × [y0, y1]`. The sub-rectangle `[x0, x] × [y0, y1]` subtends
//! `Ω(x) = au(x) − k`, where `au(x) = γ0(x) + γ1(x)` is the sum of its
//! interior angles at the corners `(x, y0)` and `(x, y1)` and `k = au(x0)`
//! (the paper's `k = 2π − γ2 − γ3`). With the paper's plane normals
//! `n0 ∝ (0, z0, −y0)`, `n1 ∝ (−z0, 0, x)`, `n2 ∝ (0, −z0, y1)`, the angles
//! `γᵢ = acos(−nᵢ·nᵢ₊₁)` are, robustly,
//!
//! ```text
//! γ0(x) = atan2(|z0| r(x, y0),  x y0)     γ1(x) = atan2(|z0| r(x, y1), −x y1)
//! ```
//!
//! with `r(x, y) = √(x² + y² + z0²)` the distance to the corner. `u1` fixes `x`
//! by `Ω(x) = u1 Ω` in closed form (the paper's `cu`, `xu`); `u2` then fixes `y` on the
//! segment at `x`, uniform in `h = y / √(d² + y²)`, `d = √(x² + z0²)`.
//!
//! # Fewer inverse trigonometric functions
//!
//! The paper's setup takes four `acos` (here `atan2`) for `k` and `Ω`; only
//! one is needed. `Ω` is the sum of the two triangles' solid angles by Van
//! Oosterom and Strackee, `Ω/2 = arg(D1 + iN) + arg(D2 + iN)` with the common
//! `N = |z0| w h` (the triple product of either half), so
//! `Ω = 2 atan2(N (D1 + D2), D1 D2 − N²)`: one `atan2`, whose imaginary part
//! has no cancellation for small rectangles (the difference `au(x1) − au(x0)`
//! of angles near π does). The sampler needs `k` only through
//! `sin(u1 Ω + k)` and `cos(u1 Ω + k)`, so it keeps `e^{ik}`, the product of
//! the two corner angles' complex numbers
//! `(x0 y0 + i |z0| r(x0, y0)) (−x0 y1 + i |z0| r(x0, y1))` over its modulus
//! `(x0² + z0²) √(y0² + z0²) √(y1² + z0²)`, and turns `sin_cos(u1 Ω)` by it.
//! What does not depend on the point (the unit edges, their normal, the
//! extent) is a [`Rectangle`], built once per light. The one `atan2` and the
//! sampler's `sin_cos` are fdlibm's kernels with the reductions these
//! arguments need (`warp::trig`), not libm's general functions.
//!
//! # Numeric guards
//!
//! - Everything runs in f64: the solve subtracts `k` from angles near π, which
//!   in f32 loses ~1e-7/Ω of relative precision for small or grazing
//!   rectangles. Inputs and outputs stay f32.
//! - The paper's `cu = sign(fu)/√(fu² + b0²)` with `fu = (b0 cos au − b1)/sin au`
//!   is multiplied through by `|sin au|`, which gives the same value but needs
//!   no division by `sin au = 0` at `au = π`.
//! - As in the paper, `cu` is clamped to `[−1, 1]`, `xu` to `[x0, x1]` and `yv`
//!   to `[y0, y1]`. The paper's `ε` test on `hv² → 1` is subsumed: there
//!   `hv d / √(1 − hv²)` is ±∞, which the clamp sends to the matching edge.

use glam::{DVec3, Vec2, Vec3};

use super::parallelogram::{invert_parallelogram, sample_parallelogram, uniform_pdf};
use super::trig;
use crate::pdf::{Pdf, SolidAngle};

/// The largest `|cos|` between `ex` and `ey` accepted as perpendicular:
/// tolerates the rounding of transformed rectangles, while the error of
/// treating such a near-rectangle as a rectangle stays below ~1e-4.
const MAX_EDGE_COSINE: f64 = 1e-4;

/// A rectangle `corner + [0, 1] ex + [0, 1] ey` prepared for solid-angle
/// sampling from any point: its unit edges, their normal and its extent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rectangle {
    corner: Vec3,
    ex: Vec3,
    ey: Vec3,
    /// Unit `ex`, `ey` and `x × y`.
    x: DVec3,
    y: DVec3,
    z: DVec3,
    width: f64,
    height: f64,
}

/// A rectangle seen from a point: its extent `[x0, x1] × [y0, y1]` and plane
/// offset `z0 < 0` in the frame of the point.
#[derive(Clone, Copy, Debug)]
struct Extent {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    z0: f64,
}

impl Rectangle {
    /// `ex`, `ey` need not be unit but must be perpendicular. `None` when the
    /// edges are zero, infinite or not perpendicular (`|cos| > 1e-4`).
    pub fn new(corner: Vec3, ex: Vec3, ey: Vec3) -> Option<Self> {
        let (edge_x, edge_y) = (ex.as_dvec3(), ey.as_dvec3());
        let (width, height) = (edge_x.length(), edge_y.length());
        if !(width > 0.0 && height > 0.0 && width.is_finite() && height.is_finite()) {
            return None;
        }
        let (x, y) = (edge_x / width, edge_y / height);
        if x.dot(y).abs() > MAX_EDGE_COSINE {
            return None;
        }
        Some(Self {
            corner,
            ex,
            ey,
            x,
            y,
            z: x.cross(y),
            width,
            height,
        })
    }

    /// The extent seen from `p`; `None` when `p` lies in the plane.
    #[inline]
    fn extent(&self, p: Vec3) -> Option<Extent> {
        let d = (self.corner - p).as_dvec3();
        // As in Ureña et al. 2013: the frame's z turned away from the rectangle.
        let z0 = -d.dot(self.z).abs();
        if z0 == 0.0 {
            return None;
        }
        let (x0, y0) = (d.dot(self.x), d.dot(self.y));
        Some(Extent {
            x0,
            x1: x0 + self.width,
            y0,
            y1: y0 + self.height,
            z0,
        })
    }

    /// The solid angle the rectangle subtends at the point of `e`, and the
    /// distances `r(x0, y0)`, `r(x0, y1)` to the corners at `x0`: the two
    /// triangles `(x0, y0) (x1, y0) (x1, y1)` and `(x0, y0) (x1, y1) (x0, y1)`
    /// by Van Oosterom–Strackee (module documentation), one `atan2`.
    /// Always inlined: with two callers LLVM kept it out of line, and the
    /// call cost the light sample 20 instructions (docs/performance.md).
    #[inline(always)]
    fn solid_angle(&self, e: &Extent) -> (f64, f64, f64) {
        let Extent { x0, x1, y0, y1, z0 } = *e;
        let zz = z0 * z0;
        let r = |x: f64, y: f64| (x * x + y * y + zz).sqrt();
        let (ra, rb, rc, rd) = (r(x0, y0), r(x1, y0), r(x1, y1), r(x0, y1));
        // Dot products of the corner directions a..d, in the frame of the point.
        let ab = x0 * x1 + y0 * y0 + zz;
        let ac = x0 * x1 + y0 * y1 + zz;
        let bc = x1 * x1 + y0 * y1 + zz;
        let ad = x0 * x0 + y0 * y1 + zz;
        let cd = x0 * x1 + y1 * y1 + zz;
        let d1 = ra * rb * rc + ab * rc + ac * rb + bc * ra;
        let d2 = ra * rc * rd + ac * rd + ad * rc + cd * ra;
        let n = -z0 * self.width * self.height;
        let omega = 2.0 * trig::atan2(n * (d1 + d2), d1 * d2 - n * n);
        (omega, ra, rd)
    }

    /// The spherical rectangle seen from `p`; `None` when `p` lies in the
    /// rectangle's plane or the solid angle is too small to give a finite
    /// f32 density.
    #[inline]
    pub fn seen_from(&self, p: Vec3) -> Option<SphericalRectangle> {
        let e = self.extent(p)?;
        let (solid_angle, ra, rd) = self.solid_angle(&e);
        let Extent { x0, y0, y1, z0, .. } = e;
        let (l0, l1) = (hypot(y0, z0), hypot(y1, z0));
        // e^{ik} = (x0 y0 + i|z0| ra)(−x0 y1 + i|z0| rd) / modulus.
        let modulus = (x0 * x0 + z0 * z0) * l0 * l1;
        let cos_k = (-x0 * x0 * y0 * y1 - z0 * z0 * ra * rd) / modulus;
        let sin_k = -z0 * x0 * (y0 * rd - y1 * ra) / modulus;
        let rectangle = SphericalRectangle {
            corner: self.corner,
            ex: self.ex,
            ey: self.ey,
            x0,
            x1: e.x1,
            y0,
            y1,
            z0,
            b0: -y0 / l0,
            b1: y1 / l1,
            cos_k,
            sin_k,
            solid_angle,
        };
        rectangle.pdf().is_positive().then_some(rectangle)
    }

    /// [`SphericalRectangle::pdf`] of the rectangle seen from `p` without the
    /// rest of its setup; zero where [`Rectangle::seen_from`] is `None`.
    #[inline]
    pub fn pdf_from(&self, p: Vec3) -> Pdf<SolidAngle> {
        self.extent(p)
            .map_or(Pdf::ZERO, |e| uniform_pdf(self.solid_angle(&e).0 as f32))
    }
}

/// The spherical rectangle that a rectangle subtends at a point, precomputed
/// for sampling it uniformly by solid angle (Ureña, Fajardo, King 2013).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphericalRectangle {
    /// The rectangle `corner + [0, 1] ex + [0, 1] ey`.
    corner: Vec3,
    ex: Vec3,
    ey: Vec3,
    /// Its extent `[x0, x1] × [y0, y1]` and plane offset `z0 < 0` in the
    /// frame of the point.
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    z0: f64,
    /// The z components of the normals `n0`, `n2` of the planes through the
    /// point and the edges `y = y0` and `y = y1`.
    b0: f64,
    b1: f64,
    /// `cos k`, `sin k` of `k = au(x0)`.
    cos_k: f64,
    sin_k: f64,
    solid_angle: f64,
}

impl SphericalRectangle {
    /// The rectangle `corner + [0, 1] ex + [0, 1] ey` seen from `p`; `ex`, `ey`
    /// need not be unit but must be perpendicular. `None` when `p` lies in the
    /// rectangle's plane, when the edges are zero, infinite or not
    /// perpendicular (`|cos| > 1e-4`), or when the solid angle is too small to
    /// give a finite f32 density. [`Rectangle::seen_from`] without the setup
    /// that does not depend on `p`.
    pub fn new(p: Vec3, corner: Vec3, ex: Vec3, ey: Vec3) -> Option<Self> {
        Rectangle::new(corner, ex, ey)?.seen_from(p)
    }

    /// The solid angle `Ω` (sr).
    #[inline]
    pub fn solid_angle(&self) -> f32 {
        self.solid_angle as f32
    }

    /// The solid-angle density `1/Ω` of the direction towards [`Self::sample`].
    #[inline]
    pub fn pdf(&self) -> Pdf<SolidAngle> {
        uniform_pdf(self.solid_angle as f32)
    }

    /// The point of the rectangle whose direction from `p` is uniform by solid
    /// angle, for `u` uniform on the square.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Vec3 {
        let (x0, x1, y0, y1, z0) = (self.x0, self.x1, self.y0, self.y1, self.z0);
        // x: the sub-rectangle [x0, xu] × [y0, y1] subtends u1 Ω (Ureña et al. 2013).
        // au = u1 Ω + k, by turning u1 Ω by e^{ik}.
        let (sin_t, cos_t) = trig::sin_cos(u.x as f64 * self.solid_angle);
        let sin_au = sin_t * self.cos_k + cos_t * self.sin_k;
        let cos_au = cos_t * self.cos_k - sin_t * self.sin_k;
        let cu = (-sin_au / hypot(self.b0 * cos_au - self.b1, self.b0 * sin_au)).clamp(-1.0, 1.0);
        let xu = (-cu * z0 / (1.0 - cu * cu).sqrt()).clamp(x0, x1);
        // y: h = y / √(d² + y²) uniform between its values at y0 and y1 (ibid.).
        let d = hypot(xu, z0);
        let (h0, h1) = (y0 / hypot(d, y0), y1 / hypot(d, y1));
        let hv = h0 + u.y as f64 * (h1 - h0);
        let yv = (hv * d / (1.0 - hv * hv).sqrt()).clamp(y0, y1);
        let f = Vec2::new(
            ((xu - x0) / (x1 - x0)) as f32,
            ((yv - y0) / (y1 - y0)) as f32,
        );
        sample_parallelogram(f, self.corner, self.ex, self.ey)
    }

    /// The `u` whose [`Self::sample`] is `point` (projected onto the rectangle
    /// and clamped to it): `u1 = (au(x) − au(x0))/Ω` and `u2` the fraction of
    /// `h = y / √(d² + y²)` between its values at `y0` and `y1`.
    pub fn invert(&self, point: Vec3) -> Vec2 {
        let f =
            invert_parallelogram(point, self.corner, self.ex, self.ey).clamp(Vec2::ZERO, Vec2::ONE);
        let x = self.x0 + f.x as f64 * (self.x1 - self.x0);
        let y = self.y0 + f.y as f64 * (self.y1 - self.y0);
        let u1 = (self.corner_angles(x) - self.corner_angles(self.x0)) / self.solid_angle;
        let d = hypot(x, self.z0);
        let h = |y: f64| y / hypot(d, y);
        let u2 = (h(y) - h(self.y0)) / (h(self.y1) - h(self.y0));
        Vec2::new(u1.clamp(0.0, 1.0) as f32, u2.clamp(0.0, 1.0) as f32)
    }

    /// `au(x) = γ0(x) + γ1(x)`, the interior angles of the sub-rectangle
    /// `[x0, x] × [y0, y1]` at its corners `(x, y0)` and `(x, y1)`.
    fn corner_angles(&self, x: f64) -> f64 {
        let (y0, y1, z0) = (self.y0, self.y1, self.z0);
        let r = |y: f64| DVec3::new(x, y, z0).length();
        (-z0 * r(y0)).atan2(x * y0) + (-z0 * r(y1)).atan2(-x * y1)
    }
}

/// √(a² + b²) without libm's overflow-safe (and slow) `hypot`: f64 has range
/// to spare for any scene coordinates that fit in f32.
#[inline]
fn hypot(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::warp::parallelogram::parallelogram_pdf;
    use crate::warp::spherical_triangle::spherical_triangle_solid_angle;
    use crate::warp::spherical_triangle::tests::{solid_angle_by_quadrature, vector_irradiance};
    use crate::warp::triangle::tests::{
        assert_unbiased_to_half_percent, assert_within_4_sigma, grid, monte_carlo,
    };

    /// Rectangles `(p, corner, ex, ey)`: the point above the middle, oblique
    /// (tilted rectangle, point off its axis), off to the side, nearly grazing
    /// from outside, and seen from behind.
    const CONFIGS: [(Vec3, Vec3, Vec3, Vec3); 5] = [
        (
            Vec3::new(0.5, 0.5, 1.0),
            Vec3::ZERO,
            Vec3::new(1.2, 0.0, 0.0),
            Vec3::new(0.0, 0.8, 0.0),
        ),
        (
            Vec3::new(-0.3, 0.4, 0.2),
            Vec3::new(0.5, -0.2, 1.0),
            Vec3::new(0.6, 0.0, 0.8),
            Vec3::new(0.0, 1.5, 0.0),
        ),
        (
            Vec3::new(-1.5, 2.0, 0.7),
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.6, 0.0),
        ),
        (
            Vec3::new(-0.6, 0.2, 0.05),
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ),
        (
            Vec3::new(1.0, 1.0, -0.8),
            Vec3::new(0.2, 0.1, 0.0),
            Vec3::new(0.0, 1.1, 0.0),
            Vec3::new(0.9, 0.0, 0.0),
        ),
    ];

    #[test]
    fn solid_angle_matches_quadrature_and_two_triangles() {
        // Tolerance 1e-4 relative for the midpoint rule (integrand scale ≥ 0.05
        // vs cells ≤ 0.004; agreement measured ≤ 3e-6), 1e-5 for the two Van
        // Oosterom–Strackee triangles, exact up to f32 rounding.
        for (p, s, ex, ey) in CONFIGS {
            let omega = SphericalRectangle::new(p, s, ex, ey).unwrap().solid_angle() as f64;
            let exact = solid_angle_by_quadrature(p, s, ex, ey, false);
            assert!(
                (omega / exact - 1.0).abs() < 1e-4,
                "Ω = {omega}, quadrature {exact}"
            );
            let [a, b, c, d] = [s, s + ex, s + ex + ey, s + ey].map(|v| v - p);
            let halves =
                spherical_triangle_solid_angle(a, b, c) + spherical_triangle_solid_angle(a, c, d);
            assert!(
                (omega / halves as f64 - 1.0).abs() < 1e-5,
                "Ω = {omega}, triangles {halves}"
            );
        }
    }

    #[test]
    fn the_pdf_alone_equals_the_full_setups() {
        for (p, s, ex, ey) in CONFIGS {
            let rectangle = Rectangle::new(s, ex, ey).unwrap();
            let full = rectangle.seen_from(p).unwrap().pdf();
            assert_eq!(rectangle.pdf_from(p), full);
        }
        let rectangle = Rectangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        assert_eq!(rectangle.pdf_from(Vec3::new(0.3, 0.4, 0.0)), Pdf::ZERO);
    }

    #[test]
    fn tiny_rectangles_keep_their_solid_angle() {
        // 10⁻³ square seen from 10³ along its axis: Ω = A/d² (1 − O(10⁻¹²)).
        // Ω as au(x1) − au(x0), angles near π/2 each, would be off by ~10⁻⁴.
        let (side, distance) = (1e-3f32, 1e3f32);
        let p = Vec3::new(0.5 * side, 0.5 * side, distance);
        let omega = SphericalRectangle::new(p, Vec3::ZERO, side * Vec3::X, side * Vec3::Y)
            .unwrap()
            .solid_angle() as f64;
        let expected = (side as f64 / distance as f64).powi(2);
        assert!((omega / expected - 1.0).abs() < 1e-6, "Ω = {omega}");
    }

    #[test]
    fn area_and_solid_angle_sampling_agree_with_the_closed_forms() {
        // Ω by area sampling (mean of cos θq / d² / pdf_A), and the cosine
        // integral ∫ n·ω dω by both strategies, against Ω and Lambert's formula.
        let normal = Vec3::new(-0.2, 0.4, 1.0).normalize();
        for (i, (p, s, ex, ey)) in CONFIGS.into_iter().enumerate() {
            let rectangle = SphericalRectangle::new(p, s, ex, ey).unwrap();
            let omega = rectangle.solid_angle() as f64;
            let plane = ex.cross(ey).normalize();
            let pdf_area = parallelogram_pdf(ex, ey).value() as f64;
            let cosine = |d: Vec3| normal.dot(d.normalize()) as f64;
            let by_area = |f: &dyn Fn(Vec3) -> f64, u: Vec2| {
                let d = sample_parallelogram(u, s, ex, ey) - p;
                let cos_q = plane.dot(d).abs() as f64 / d.length() as f64;
                f(d) * cos_q / d.length_squared() as f64 / pdf_area
            };
            let seed = 10 * i as u64;
            let n = 1 << 18;
            let what = format!("config {i}");
            assert_within_4_sigma(&what, monte_carlo(seed, n, |u| by_area(&|_| 1.0, u)), omega);
            let exact =
                vector_irradiance(p, &[s, s + ex, s + ex + ey, s + ey]).dot(normal.as_dvec3());
            assert_within_4_sigma(
                &what,
                monte_carlo(seed + 1, n, |u| by_area(&cosine, u)),
                exact,
            );
            // The solid-angle warp under test; area sampling, whose 1/d² can
            // make its variance huge, is the independent cross-check.
            let by_solid_angle = |u| cosine(rectangle.sample(u) - p) * omega;
            let estimate = monte_carlo(seed + 2, n, by_solid_angle);
            assert_unbiased_to_half_percent(&what, estimate, exact, omega);
        }
    }

    #[test]
    fn every_sampled_point_lies_in_the_rectangle() {
        // In its plane to f32 rounding, and inside the edges.
        for (i, (p, s, ex, ey)) in CONFIGS.into_iter().enumerate() {
            let rectangle = SphericalRectangle::new(p, s, ex, ey).unwrap();
            let plane = ex.cross(ey).normalize();
            for k in 0..4096 {
                let u = crate::rng::SampleStream::new(i as u64, 1, k).next_2d();
                let q = rectangle.sample(u);
                assert!(
                    plane.dot(q - s).abs() < 1e-6,
                    "config {i}: {u} → {q} off the plane"
                );
                let f = invert_parallelogram(q, s, ex, ey);
                let inside =
                    f.cmpge(Vec2::splat(-1e-6)).all() && f.cmple(Vec2::splat(1.0 + 1e-6)).all();
                assert!(inside, "config {i}: {u} → {q} outside, at {f}");
            }
        }
    }

    #[test]
    fn invert_undoes_sample() {
        for (p, s, ex, ey) in CONFIGS {
            let rectangle = SphericalRectangle::new(p, s, ex, ey).unwrap();
            let mut worst = 0.0f32;
            for u in grid(32) {
                let back = rectangle.invert(rectangle.sample(u));
                worst = worst.max((back - u).abs().max_element());
            }
            assert!(worst < 1e-5, "worst |invert(sample(u)) − u| = {worst}");
        }
    }

    #[test]
    fn degenerate_rectangles_are_rejected() {
        let (s, ex, ey) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let above = Vec3::new(0.3, 0.4, 1.0);
        assert!(SphericalRectangle::new(above, s, ex, ey).is_some());
        assert_eq!(
            SphericalRectangle::new(Vec3::new(0.3, 0.4, 0.0), s, ex, ey),
            None
        ); // in the plane, inside
        assert_eq!(
            SphericalRectangle::new(Vec3::new(2.0, 0.4, 0.0), s, ex, ey),
            None
        ); // in the plane, outside
        assert_eq!(SphericalRectangle::new(above, s, Vec3::ZERO, ey), None);
        assert_eq!(
            SphericalRectangle::new(above, s, ex, Vec3::new(0.1, 1.0, 0.0)),
            None
        ); // not perpendicular
        assert_eq!(
            SphericalRectangle::new(above, s, ex, Vec3::splat(f32::NAN)),
            None
        );
    }
}
