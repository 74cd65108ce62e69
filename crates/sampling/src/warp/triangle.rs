//! Uniform sampling of a triangle by area — the square-root map and Heitz's
//! low-distortion map, with their inverses — and the triangle's area density.
//!
//! Barycentrics are `[b0, b1, b2]`, the point `b0 A + b1 B + b2 C`.

use glam::{Vec2, Vec3};

use super::parallelogram::{parallelogram_area, uniform_pdf};
use crate::pdf::{Area, Pdf};

/// Uniform barycentrics by the square-root map: `s = √u1`,
/// `b = (1 − s, s (1 − u2), s u2)` (Osada et al. 2002, "Shape
/// distributions"). Simple, but it squeezes the square's edge `u1 = 0` into
/// the vertex `A`.
#[inline]
pub fn sample_uniform_triangle(u: Vec2) -> [f32; 3] {
    let s = u.x.sqrt();
    [1.0 - s, s * (1.0 - u.y), s * u.y]
}

/// The inverse of [`sample_uniform_triangle`]: `u1 = s²`, `u2 = b2 / s` with
/// `s = b1 + b2`; at vertex `A` (`s = 0`), where every `u2` meets, `u2 = 0`.
#[inline]
pub fn invert_uniform_triangle(b: [f32; 3]) -> Vec2 {
    let s = b[1] + b[2];
    Vec2::new(s * s, if s > 0.0 { b[2] / s } else { 0.0 })
}

/// Uniform barycentrics by Heitz's low-distortion map (Heitz 2019, "A
/// Low-Distortion Map Between Triangle and Square"): the half `u1 < u2` of
/// the square goes to `b0 = u1/2`, `b1 = u2 − u1/2` (the half `b0 < b1` of
/// the triangle), the other half to `b1 = u2/2`, `b0 = u1 − u2/2`. Both are
/// shears of determinant ½: uniform, and no vertex is singular.
#[inline]
pub fn sample_uniform_triangle_heitz(u: Vec2) -> [f32; 3] {
    let (b0, b1) = if u.x < u.y {
        let b0 = 0.5 * u.x;
        (b0, u.y - b0)
    } else {
        let b1 = 0.5 * u.y;
        (u.x - b1, b1)
    };
    [b0, b1, 1.0 - b0 - b1]
}

/// The inverse of [`sample_uniform_triangle_heitz`]: `b0 < b1` is the half
/// `u1 < u2`, where `u = (2 b0, b0 + b1)`; otherwise `u = (b0 + b1, 2 b1)`.
#[inline]
pub fn invert_uniform_triangle_heitz(b: [f32; 3]) -> Vec2 {
    if b[0] < b[1] {
        Vec2::new(2.0 * b[0], b[0] + b[1])
    } else {
        Vec2::new(b[0] + b[1], 2.0 * b[1])
    }
}

/// The area `½ ‖(b − a) × (c − a)‖` of the triangle `abc`.
#[inline]
pub fn triangle_area(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    0.5 * parallelogram_area(b - a, c - a)
}

/// The area density `1 / area` of uniform points on the triangle `abc`, as
/// both maps produce; zero for a degenerate (zero-area) triangle.
#[inline]
pub fn uniform_triangle_pdf(a: Vec3, b: Vec3, c: Vec3) -> Pdf<Area> {
    uniform_pdf(triangle_area(a, b, c))
}

/// The point `b0 a + b1 b + b2 c` of the barycentrics `bary`.
#[inline]
pub fn triangle_point(a: Vec3, b: Vec3, c: Vec3, bary: [f32; 3]) -> Vec3 {
    bary[0] * a + bary[1] * b + bary[2] * c
}

#[cfg(test)]
pub(crate) mod tests {
    //! Also the small Monte Carlo and quadrature helpers the other polygon
    //! warps' tests share.

    use super::*;
    use crate::rng::SampleStream;

    /// The centres of an `n × n` grid of cells of the unit square.
    pub(crate) fn grid(n: u32) -> impl Iterator<Item = Vec2> {
        (0..n * n).map(move |k| Vec2::new((k % n) as f32 + 0.5, (k / n) as f32 + 0.5) / n as f32)
    }

    /// Mean and standard error of `g(u)` over `n` uniform points of the square
    /// drawn from the streams `(seed, 0, k)`.
    pub(crate) fn monte_carlo(seed: u64, n: u32, g: impl Fn(Vec2) -> f64) -> (f64, f64) {
        let (mut sum, mut sum2) = (0.0, 0.0);
        for k in 0..n {
            let x = g(SampleStream::new(seed, 0, k).next_2d());
            sum += x;
            sum2 += x * x;
        }
        let nf = n as f64;
        let mean = sum / nf;
        let variance = (sum2 / nf - mean * mean).max(0.0) * nf / (nf - 1.0);
        (mean, (variance / nf).sqrt())
    }

    /// The largest relative standard error of a Monte Carlo check: then a
    /// relative bias of 0.5 % fails its 4σ test with probability 0.9
    /// (0.5 % = (4 + 1.28)·SE).
    pub(crate) const MAX_RELATIVE_SE: f64 = 0.005 / 5.28;

    /// Asserts that a Monte Carlo `(mean, standard error)` is within four
    /// standard errors of `exact` (a false alarm has probability 6e-5).
    pub(crate) fn assert_within_4_sigma(what: &str, (mean, se): (f64, f64), exact: f64) {
        assert!(
            (mean - exact).abs() <= 4.0 * se,
            "{what}: estimate {mean} ± {se}, exact {exact} ({:.1} σ)",
            (mean - exact) / se
        );
    }

    /// [`assert_within_4_sigma`] for the estimator under test, which must
    /// also see a bias of 0.5 % of `scale` (the integral, or for an integrand
    /// of either sign the integral of its magnitude) with probability 0.9
    /// ([`MAX_RELATIVE_SE`]).
    pub(crate) fn assert_unbiased_to_half_percent(
        what: &str,
        estimate: (f64, f64),
        exact: f64,
        scale: f64,
    ) {
        assert_within_4_sigma(what, estimate, exact);
        let se = estimate.1;
        assert!(
            se <= MAX_RELATIVE_SE * scale.abs(),
            "{what}: SE {se} cannot see a 0.5 % bias of {scale}"
        );
    }

    /// The areas of the images of the `n × n` cells of the square under `map`,
    /// each taken as the planar quadrilateral of its corners' images, of area
    /// `½ ‖d1 × d2‖` for its diagonals `d1`, `d2` (exact for planar maps that
    /// send grid lines to straight segments).
    pub(crate) fn cell_image_areas(n: u32, map: impl Fn(Vec2) -> Vec3) -> Vec<f64> {
        let corner = |i: u32, j: u32| map(Vec2::new(i as f32, j as f32) / n as f32).as_dvec3();
        (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                let d1 = corner(i + 1, j + 1) - corner(i, j);
                let d2 = corner(i, j + 1) - corner(i + 1, j);
                0.5 * d1.cross(d2).length()
            })
            .collect()
    }

    const A: Vec3 = Vec3::new(0.2, -0.3, 1.0);
    const B: Vec3 = Vec3::new(1.7, 0.4, 0.6);
    const C: Vec3 = Vec3::new(-0.1, 1.2, 1.9);

    type Map = fn(Vec2) -> [f32; 3];
    type Inverse = fn([f32; 3]) -> Vec2;
    const MAPS: [(&str, Map, Inverse); 2] = [
        (
            "square root",
            sample_uniform_triangle,
            invert_uniform_triangle,
        ),
        (
            "Heitz",
            sample_uniform_triangle_heitz,
            invert_uniform_triangle_heitz,
        ),
    ];

    #[test]
    fn every_cell_of_the_square_maps_to_an_equal_share_of_the_area() {
        // Both maps send grid lines to straight segments (the square-root map
        // to rays from A and to segments parallel to BC; Heitz's is linear on
        // each half of the square, whose diagonal the grid contains), so cell
        // images are exact quadrilaterals: each must have probability 1/n².
        let n = 32;
        let pdf = uniform_triangle_pdf(A, B, C).value() as f64;
        for (name, map, _) in MAPS {
            let areas = cell_image_areas(n, |u| triangle_point(A, B, C, map(u)));
            let total: f64 = areas.iter().map(|a| a * pdf).sum();
            assert!((total - 1.0).abs() < 1e-5, "{name}: ∫ pdf dA = {total}");
            for a in areas {
                let p = a * pdf * (n * n) as f64;
                assert!(
                    (p - 1.0).abs() < 1e-3,
                    "{name}: cell probability × n² = {p}"
                );
            }
        }
    }

    #[test]
    fn invert_undoes_sample_and_barycentrics_sum_to_one() {
        for (name, map, invert) in MAPS {
            for u in grid(32) {
                let b = map(u);
                assert!(b.iter().all(|&x| x >= 0.0), "{name}: {b:?}");
                assert!((b.iter().sum::<f32>() - 1.0).abs() < 1e-6, "{name}: {b:?}");
                let back = invert(b);
                assert!(
                    (back - u).abs().max_element() < 1e-6,
                    "{name}: {u} → {back}"
                );
            }
        }
        // The singular vertex of the square-root map inverts without NaN.
        assert_eq!(invert_uniform_triangle([1.0, 0.0, 0.0]), Vec2::ZERO);
    }

    #[test]
    fn linear_function_integrates_to_area_times_centroid_value() {
        // ∫_T (α + β·q) dA = area · (α + β·centroid) for a linear integrand.
        let (alpha, beta) = (0.3, Vec3::new(-0.8, 1.3, 0.5));
        let f = |q: Vec3| alpha + beta.dot(q) as f64;
        let pdf = uniform_triangle_pdf(A, B, C).value() as f64;
        let exact = f((A + B + C) / 3.0) / pdf;
        for (seed, (name, map, _)) in MAPS.into_iter().enumerate() {
            let estimate = monte_carlo(seed as u64, 1 << 20, |u| {
                f(triangle_point(A, B, C, map(u))) / pdf
            });
            assert_unbiased_to_half_percent(name, estimate, exact, exact);
        }
    }

    #[test]
    fn area_and_degenerate_triangles() {
        let area = triangle_area(Vec3::ZERO, Vec3::X, Vec3::Y);
        assert_eq!(area, 0.5);
        assert_eq!(
            uniform_triangle_pdf(Vec3::ZERO, Vec3::X, Vec3::Y).value(),
            2.0
        );
        assert_eq!(uniform_triangle_pdf(A, B, 2.0 * B - A), Pdf::ZERO); // collinear
        assert_eq!(uniform_triangle_pdf(A, A, C), Pdf::ZERO); // coincident
    }
}
