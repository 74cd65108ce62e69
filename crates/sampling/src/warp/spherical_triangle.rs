//! Solid-angle sampling of spherical triangles — the directions in which a
//! point sees a planar triangle — after Arvo 1995, with the solid angle, the
//! density and the inverse map.
//!
//! Directions `a`, `b`, `c` run from the shading point to the vertices. The
//! sampler follows Arvo 1995 ("Stratified sampling of spherical triangles"):
//! `u1` picks the point `c'` on the arc `ac` that cuts off the sub-triangle
//! `abc'` of solid angle `u1 Ω`, `u2` the point on the arc from `b` to `c'`.
//! Arvo's closed form for `c'` subtracts nearly equal numbers for small
//! triangles (in f32 it misplaces `c'` by 0.4 % of the arc for a triangle
//! 0.1 rad across, 46 % at 0.001 rad); here `c'` comes instead from the
//! half-angle formula of the spherical excess, and `1 − cos` of short arcs from
//! chord lengths, which keep f32 to ~2e-7 of the arc down to
//! [`MIN_SPHERICAL_TRIANGLE_SOLID_ANGLE`].

use glam::{Vec2, Vec3};

use super::parallelogram::uniform_pdf;
use crate::pdf::{Pdf, SolidAngle};

/// Solid angles (sr) below which a spherical triangle counts as degenerate:
/// no sample, zero density. Such a triangle is about 1.4e-4 rad across, where
/// the f32 rounding of a unit direction (6e-8) reaches ~5e-4 of its size;
/// callers should sample its area instead.
pub const MIN_SPHERICAL_TRIANGLE_SOLID_ANGLE: f32 = 1e-8;

/// The solid angle of the spherical triangle with vertex directions `a`, `b`,
/// `c` (any non-zero lengths), by Van Oosterom & Strackee 1983:
/// `tan(Ω/2) = |a·(b×c)| / (|a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|)`,
/// which for unit vectors is `Ω = 2 atan2(|a·(b×c)|, 1 + a·b + b·c + c·a)`.
/// In `[0, 2π]`; zero for coplanar directions seen from outside the triangle.
pub fn spherical_triangle_solid_angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    // a·(b×c) = a·((b−a)×(c−a)): the differences of close directions are
    // exact in floating point, so small triangles keep their precision.
    let triple = a.dot((b - a).cross(c - a)).abs();
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * triple.atan2(denominator)
}

/// A direction sampled uniformly by solid angle in the spherical triangle
/// `abc` (directions of any non-zero length), or `None` when it is degenerate
/// (solid angle below [`MIN_SPHERICAL_TRIANGLE_SOLID_ANGLE`]).
pub fn sample_spherical_triangle(u: Vec2, a: Vec3, b: Vec3, c: Vec3) -> Option<Vec3> {
    SphericalTriangle::from_directions(a, b, c).map(|t| t.sample(u))
}

/// The solid-angle density `1/Ω` of [`sample_spherical_triangle`] at any
/// direction inside the triangle; zero for a degenerate one.
pub fn spherical_triangle_pdf(a: Vec3, b: Vec3, c: Vec3) -> Pdf<SolidAngle> {
    SphericalTriangle::from_directions(a, b, c).map_or(Pdf::ZERO, |t| t.pdf())
}

/// The `u` for which [`sample_spherical_triangle`] gives the direction `w`
/// (see [`SphericalTriangle::invert`]); `(0, 0)` for a degenerate triangle.
pub fn invert_spherical_triangle(w: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec2 {
    SphericalTriangle::from_directions(a, b, c).map_or(Vec2::ZERO, |t| t.invert(w))
}

/// A non-degenerate spherical triangle, with what sampling it needs
/// precomputed: for many samples from one shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphericalTriangle {
    /// Unit vertex directions.
    a: Vec3,
    b: Vec3,
    c: Vec3,
    solid_angle: f32,
    /// The interior angle at `a`.
    alpha: f32,
    /// `tan(θ/2)` of the arcs `ab` and `ac`.
    tan_half_ab: f32,
    tan_half_ac: f32,
    /// The unit tangent at `a` of the arc towards `c`.
    towards_c: Vec3,
}

impl SphericalTriangle {
    /// The spherical triangle that the triangle `vertices` subtends at the
    /// point `p`; `None` when it is degenerate (`p` in the triangle's plane or
    /// on a vertex, or a solid angle below
    /// [`MIN_SPHERICAL_TRIANGLE_SOLID_ANGLE`]).
    pub fn new(p: Vec3, vertices: [Vec3; 3]) -> Option<Self> {
        let [a, b, c] = vertices.map(|v| v - p);
        Self::from_directions(a, b, c)
    }

    /// The spherical triangle of the directions `a`, `b`, `c` (any non-zero
    /// lengths: the unnormalised offsets to the vertices give the most precise
    /// solid angle); `None` when it is degenerate.
    pub fn from_directions(a: Vec3, b: Vec3, c: Vec3) -> Option<Self> {
        let solid_angle = spherical_triangle_solid_angle(a, b, c);
        // Coplanar directions also cover the point inside a flat triangle
        // (Ω = 2π); a NaN from NaN input fails the comparison.
        let usable =
            solid_angle >= MIN_SPHERICAL_TRIANGLE_SOLID_ANGLE && a.dot((b - a).cross(c - a)) != 0.0;
        if !usable {
            return None;
        }
        let (a, b, c) = (a.try_normalize()?, b.try_normalize()?, c.try_normalize()?);
        let (ab, ac) = (b - a, c - a);
        // Angle between the planes oab and oac: for unit a,
        // tan α = |(a×b)×(a×c)| / ((a×b)·(a×c)) = |a·(b×c)| / ((a×b)·(a×c)).
        let alpha = a
            .dot(ab.cross(ac))
            .abs()
            .atan2(a.cross(ab).dot(a.cross(ac)));
        Some(Self {
            a,
            b,
            c,
            solid_angle,
            alpha,
            tan_half_ab: tan_half_arc(a, b),
            tan_half_ac: tan_half_arc(a, c),
            towards_c: tangent_towards(a, c)?,
        })
    }

    /// The solid angle `Ω` (sr).
    #[inline]
    pub fn solid_angle(&self) -> f32 {
        self.solid_angle
    }

    /// The solid-angle density `1/Ω` of [`Self::sample`] inside the triangle.
    #[inline]
    pub fn pdf(&self) -> Pdf<SolidAngle> {
        uniform_pdf(self.solid_angle)
    }

    /// The unit direction for the point `u` of the square: uniform by solid
    /// angle over the triangle for uniform `u`.
    pub fn sample(&self, u: Vec2) -> Vec3 {
        // c' on the arc ac such that abc' has area Â = u1 Ω (Arvo 1995).
        // The half-angle formula for the excess of the triangle with sides b',
        // c about the angle α, tan(Â/2) = t_b' t_c sin α / (1 + t_b' t_c cos α)
        // with t_x = tan(x/2),
        // solved for t_b': tan(b'/2) = sin(Â/2) / (tan(c/2) sin(α − Â/2)).
        let half_area = 0.5 * u.x * self.solid_angle;
        let t = half_area.sin() / (self.tan_half_ab * (self.alpha - half_area).sin());
        // Rounding must not carry c' past c (max/min, unlike clamp, cannot
        // panic on a NaN bound).
        let t = t.max(0.0).min(self.tan_half_ac);
        let (t2, denominator) = (t * t, 1.0 + t * t);
        let c_prime =
            self.a * ((1.0 - t2) / denominator) + self.towards_c * (2.0 * t / denominator);
        // The point at angle θ from b towards c' with 1 − cos θ = u2 (1 − b·c')
        // (Arvo 1995), where 1 − b·c' = ‖c' − b‖²/2 keeps short arcs exact.
        let one_minus_cos = u.y * 0.5 * (c_prime - self.b).length_squared();
        let sin_theta = (one_minus_cos * (2.0 - one_minus_cos)).max(0.0).sqrt();
        match tangent_towards(self.b, c_prime) {
            Some(t) => (self.b * (1.0 - one_minus_cos) + t * sin_theta).normalize(),
            None => self.b,
        }
    }

    /// The `u` whose [`Self::sample`] is the direction `w` (after pbrt-v4's
    /// `InvertSphericalTriangleSample`): `c'` is where the great circle
    /// through `b` and `w` meets the arc `ac`, `u1 = Ω(abc')/Ω` and
    /// `u2 = (1 − b·w)/(1 − b·c')`. Clamped to `[0, 1]²`; at `w = b`, where
    /// every `u1` meets, `u = (0, 0)`. Precise to ~2e-6 for well-shaped
    /// triangles, less near `b` and for slivers.
    pub fn invert(&self, w: Vec3) -> Vec2 {
        let (a, b, c) = (self.a, self.b, self.c);
        let Some(c_prime) = b.cross(w - b).cross(a.cross(c - a)).try_normalize() else {
            return Vec2::ZERO;
        };
        // Of the two antipodal intersections, the one on the arc from a to c.
        let c_prime = if c_prime.dot(a + c) < 0.0 {
            -c_prime
        } else {
            c_prime
        };
        let u1 = spherical_triangle_solid_angle(a, b, c_prime) / self.solid_angle;
        let u2 = (w - b).length_squared() / (c_prime - b).length_squared();
        // `max` first: it also maps a NaN (c' = b, impossible here) to 0.
        Vec2::new(u1, u2).max(Vec2::ZERO).min(Vec2::ONE)
    }
}

/// `tan(θ/2) = sin θ / (1 + cos θ) = ‖x × y‖ / (1 + x·y)` for the arc `θ`
/// between the unit vectors `x` and `y`; +∞ (not a negative number) when
/// rounding puts `1 + x·y` at or below zero for nearly antipodal `x`, `y` — a
/// shading point on the line of a light triangle's edge.
#[inline]
fn tan_half_arc(x: Vec3, y: Vec3) -> f32 {
    let one_plus_cos = 1.0 + x.dot(y);
    if one_plus_cos > 0.0 {
        x.cross(y - x).length() / one_plus_cos
    } else {
        f32::INFINITY
    }
}

#[cfg(test)]
mod edge_line_tests {
    #[test]
    fn a_point_on_the_line_of_an_edge_samples_without_panicking() {
        // A shading point 1e-7 above the diagonal a–c of a quad lamp's other
        // half: a and c are antipodal to rounding, and 1 + a·c < 0 in f32
        // (found by a scan; it panicked in `clamp` before the fix).
        let p = glam::Vec3::new(0.02375, 1e-7, 0.02375);
        let triangle = [
            glam::Vec3::new(0.0, 0.0, 0.0),
            glam::Vec3::new(1.0, 0.0, 0.0),
            glam::Vec3::new(1.0, 0.0, 1.0),
        ];
        let t = super::SphericalTriangle::new(p, triangle).expect("a visible triangle");
        for i in 0..64 {
            let u = crate::SampleStream::new(0, 0, i).next_2d();
            assert!(t.sample(u).is_finite());
        }
    }
}

/// The unit tangent at the unit vector `from` of the great arc towards `to`
/// (Gram–Schmidt on `to − from`, exact for close directions); `None` when
/// `to = ±from`.
#[inline]
fn tangent_towards(from: Vec3, to: Vec3) -> Option<Vec3> {
    let d = to - from;
    (d - from * from.dot(d)).try_normalize()
}

#[cfg(test)]
pub(crate) mod tests {
    //! Also the solid-angle quadrature and Lambert's formula that the
    //! spherical rectangle's tests share.

    use glam::DVec3;

    use super::*;
    use crate::warp::triangle::tests::{
        assert_unbiased_to_half_percent, assert_within_4_sigma, grid, monte_carlo,
    };
    use crate::warp::triangle::{sample_uniform_triangle, triangle_point, uniform_triangle_pdf};

    /// The solid angle at `p` of the parallelogram `origin + [0,1]e1 + [0,1]e2`
    /// (or of its half, the triangle `origin, origin + e1, origin + e2`), as
    /// `∫ cos θq / ‖p − q‖² dq` by the midpoint rule on 400 × 400 cells of the
    /// parameter square (for the triangle through Duffy's map
    /// `q = origin + s e1 + s t (e2 − e1)`, of Jacobian `s ‖e1 × e2‖`).
    pub(crate) fn solid_angle_by_quadrature(
        p: Vec3,
        origin: Vec3,
        e1: Vec3,
        e2: Vec3,
        triangle: bool,
    ) -> f64 {
        let n = 400;
        let (p, origin, e1, e2) = (
            p.as_dvec3(),
            origin.as_dvec3(),
            e1.as_dvec3(),
            e2.as_dvec3(),
        );
        let normal = e1.cross(e2);
        let area = normal.length();
        let normal = normal / area;
        let mut sum = 0.0;
        for k in 0..n * n {
            let s = ((k % n) as f64 + 0.5) / n as f64;
            let t = ((k / n) as f64 + 0.5) / n as f64;
            let (q, jacobian) = if triangle {
                (origin + s * e1 + s * t * (e2 - e1), s * area)
            } else {
                (origin + s * e1 + t * e2, area)
            };
            let d = p - q;
            sum += normal.dot(d).abs() / d.length().powi(3) * jacobian;
        }
        sum / (n * n) as f64
    }

    /// `∫ ω dω` over the spherical polygon that the planar polygon `vertices`
    /// subtends at `p`, by Lambert's formula `½ Σᵢ Θᵢ ĝᵢ`: `Θᵢ` the arc of
    /// edge `i`, `ĝᵢ` the unit normal of the plane through `p` and that edge,
    /// oriented towards the polygon. `n · (∫ ω dω)` is the irradiance of a
    /// unit-radiance polygon on a receiver of normal `n`.
    pub(crate) fn vector_irradiance(p: Vec3, vertices: &[Vec3]) -> DVec3 {
        let d: Vec<DVec3> = vertices
            .iter()
            .map(|v| (*v - p).as_dvec3().normalize())
            .collect();
        let mut sum = DVec3::ZERO;
        for i in 0..d.len() {
            let (x, y) = (d[i], d[(i + 1) % d.len()]);
            sum += 0.5 * x.angle_between(y) * x.cross(y).normalize();
        }
        // Every direction to a planar polygon lies on the same side of its plane.
        let plane = (vertices[1] - vertices[0])
            .cross(vertices[2] - vertices[0])
            .as_dvec3();
        if sum.dot(plane) * (vertices[0] - p).as_dvec3().dot(plane) < 0.0 {
            -sum
        } else {
            sum
        }
    }

    /// Triangles and viewpoints `(p, vertices)`: frontal, oblique, nearly
    /// grazing from outside, close above the interior (Ω near 2π), and seen
    /// from behind with the opposite winding.
    const CONFIGS: [(Vec3, [Vec3; 3]); 5] = [
        (
            Vec3::ZERO,
            [
                Vec3::new(-0.5, -0.4, 1.0),
                Vec3::new(0.6, -0.3, 1.0),
                Vec3::new(0.1, 0.7, 1.0),
            ],
        ),
        (
            Vec3::ZERO,
            [
                Vec3::new(1.0, 0.2, 0.5),
                Vec3::new(2.0, 1.0, 1.5),
                Vec3::new(0.8, 1.5, 0.3),
            ],
        ),
        (
            Vec3::new(0.0, 0.0, 0.05),
            [
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(2.0, 0.5, 0.0),
                Vec3::new(1.2, 1.3, 0.0),
            ],
        ),
        (
            Vec3::new(0.1, 0.2, 0.1),
            [
                Vec3::new(-2.0, -2.0, 0.0),
                Vec3::new(3.0, -1.0, 0.0),
                Vec3::new(0.0, 3.0, 0.0),
            ],
        ),
        (
            Vec3::new(2.5, 1.0, 0.2),
            [
                Vec3::new(0.8, 1.5, 0.3),
                Vec3::new(2.0, 1.0, 1.5),
                Vec3::new(1.0, 0.2, 0.5),
            ],
        ),
    ];

    #[test]
    fn solid_angle_matches_quadrature_over_the_triangle() {
        // Tolerance 1e-4 relative: the integrands are smooth on the cells
        // (scale ≥ 0.1 vs cells ≤ 0.0125), agreement measured ≤ 2e-6.
        for (p, [v0, v1, v2]) in CONFIGS {
            let exact = solid_angle_by_quadrature(p, v0, v1 - v0, v2 - v0, true);
            let omega = SphericalTriangle::new(p, [v0, v1, v2])
                .unwrap()
                .solid_angle() as f64;
            assert!(
                (omega / exact - 1.0).abs() < 1e-4,
                "Ω = {omega}, quadrature {exact}"
            );
            // Unit directions and the vertex order do not matter.
            let [a, b, c] = [v0, v1, v2].map(|v| (v - p).normalize());
            for omega in [
                spherical_triangle_solid_angle(a, b, c),
                spherical_triangle_solid_angle(c, a, b),
            ] {
                assert!(
                    (omega as f64 / exact - 1.0).abs() < 1e-4,
                    "unit directions: Ω = {omega}"
                );
            }
        }
    }

    #[test]
    fn area_and_solid_angle_sampling_agree_with_the_closed_forms() {
        // Ω by area sampling (mean of cos θq / d² / pdf_A), and the cosine
        // integral ∫ n·ω dω by both strategies, against Ω and Lambert's formula.
        let normal = Vec3::new(0.3, -0.2, 1.0).normalize();
        for (i, (p, v)) in CONFIGS.into_iter().enumerate() {
            let triangle = SphericalTriangle::new(p, v).unwrap();
            let omega = triangle.solid_angle() as f64;
            let plane = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
            let pdf_area = uniform_triangle_pdf(v[0], v[1], v[2]).value() as f64;
            let by_area = |f: fn(Vec3, Vec3) -> f64| {
                move |u: Vec2| {
                    let d = triangle_point(v[0], v[1], v[2], sample_uniform_triangle(u)) - p;
                    let cos_q = plane.dot(d).abs() as f64 / d.length() as f64;
                    f(normal, d.normalize()) * cos_q / d.length_squared() as f64 / pdf_area
                }
            };
            let seed = 10 * i as u64;
            let n = 1 << 18;
            let what = format!("config {i}");
            assert_within_4_sigma(&what, monte_carlo(seed, n, by_area(|_, _| 1.0)), omega);
            let exact = vector_irradiance(p, &v).dot(normal.as_dvec3());
            let cosine = |n: Vec3, w: Vec3| n.dot(w) as f64;
            assert_within_4_sigma(&what, monte_carlo(seed + 1, n, by_area(cosine)), exact);
            // The solid-angle warp under test; area sampling, whose 1/d² can
            // make its variance huge, is the independent cross-check.
            let by_solid_angle = |u| cosine(normal, triangle.sample(u)) * omega;
            let estimate = monte_carlo(seed + 2, n, by_solid_angle);
            assert_unbiased_to_half_percent(&what, estimate, exact, omega);
        }
    }

    #[test]
    fn every_sampled_direction_hits_the_triangle() {
        // Ray–plane intersection, then signed sub-areas as barycentrics; the
        // slack 1e-5 covers the f32 rounding of the direction.
        for (i, (p, v)) in CONFIGS.into_iter().enumerate() {
            let triangle = SphericalTriangle::new(p, v).unwrap();
            let [p, v0, v1, v2] = [p, v[0], v[1], v[2]].map(|x| x.as_dvec3());
            let plane = (v1 - v0).cross(v2 - v0);
            for k in 0..4096 {
                let u = crate::rng::SampleStream::new(i as u64, 1, k).next_2d();
                let w = triangle.sample(u).as_dvec3();
                assert!((w.length() - 1.0).abs() < 1e-6);
                let t = (v0 - p).dot(plane) / w.dot(plane);
                assert!(t > 0.0, "config {i}: {u} points away");
                let q = p + t * w;
                let bary = [(v1, v2), (v2, v0), (v0, v1)]
                    .map(|(x, y)| (x - q).cross(y - q).dot(plane) / plane.length_squared());
                assert!(
                    bary.iter().all(|&b| b > -1e-5),
                    "config {i}: {u} misses, {bary:?}"
                );
            }
        }
    }

    #[test]
    fn invert_undoes_sample() {
        // Well-shaped triangles (frontal, oblique, seen from behind) and the
        // grazing one; u2 ≥ 1/64 keeps away from b, where u1 is undefined.
        for (p, v) in [CONFIGS[0], CONFIGS[1], CONFIGS[4], CONFIGS[2]] {
            let triangle = SphericalTriangle::new(p, v).unwrap();
            let mut worst = 0.0f32;
            for u in grid(32) {
                let back = triangle.invert(triangle.sample(u));
                worst = worst.max((back - u).abs().max_element());
            }
            assert!(worst < 2e-5, "worst |invert(sample(u)) − u| = {worst}");
        }
    }

    #[test]
    fn degenerate_triangles_give_no_sample_and_zero_density() {
        let (a, b) = (Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 1.0));
        let cases = [
            (a, b, 2.0 * b - a),                            // collinear vertices
            (a, a, b),                                      // coincident vertices
            (Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)),   // point in the plane, outside
            (Vec3::X, Vec3::Y, Vec3::new(-1.0, -1.0, 0.0)), // point in the plane, inside
            (Vec3::ZERO, a, b),                             // point on a vertex
            (a, a + 1e-4 * Vec3::X, a + 1e-4 * Vec3::Y),    // Ω = 5e-9 < the threshold
        ];
        for (a, b, c) in cases {
            let omega = spherical_triangle_solid_angle(a, b, c);
            assert!(omega.is_finite());
            assert_eq!(sample_spherical_triangle(Vec2::splat(0.5), a, b, c), None);
            assert_eq!(spherical_triangle_pdf(a, b, c), Pdf::ZERO);
            assert_eq!(invert_spherical_triangle(a, a, b, c), Vec2::ZERO);
        }
        // Just above the threshold, sampling still works.
        let (b, c) = (a + 2e-4 * Vec3::X, a + 2e-4 * Vec3::Y);
        let w = sample_spherical_triangle(Vec2::new(0.3, 0.6), a, b, c).unwrap();
        assert!(spherical_triangle_pdf(a, b, c).value() > 1e7);
        assert!(
            (w - a).length() < 3e-4,
            "{w} strays from the 2e-4 wide triangle"
        );
    }
}
