//! Uniform sampling of a parallelogram by area, its inverse and its area density.

use glam::{Vec2, Vec3};

use crate::pdf::{Area, Pdf};

/// The point `origin + u1 e1 + u2 e2` of the parallelogram spanned by `e1`
/// and `e2` at `origin`; uniform by area because the map is linear.
#[inline]
pub fn sample_parallelogram(u: Vec2, origin: Vec3, e1: Vec3, e2: Vec3) -> Vec3 {
    origin + u.x * e1 + u.y * e2
}

/// The area `‖e1 × e2‖` of the parallelogram spanned by `e1` and `e2`.
#[inline]
pub fn parallelogram_area(e1: Vec3, e2: Vec3) -> f32 {
    e1.cross(e2).length()
}

/// The area density `1 / ‖e1 × e2‖` of [`sample_parallelogram`]; zero for a
/// degenerate (flat or infinite) parallelogram.
#[inline]
pub fn parallelogram_pdf(e1: Vec3, e2: Vec3) -> Pdf<Area> {
    uniform_pdf(parallelogram_area(e1, e2))
}

/// The parameters `u` with `sample_parallelogram(u, origin, e1, e2) = p`.
///
/// `p` is first projected along the normal onto the parallelogram's plane; a
/// point outside the parallelogram gives coordinates outside `[0, 1]²`. A
/// degenerate parallelogram (`e1 × e2 = 0`) gives `(0, 0)`.
#[inline]
pub fn invert_parallelogram(p: Vec3, origin: Vec3, e1: Vec3, e2: Vec3) -> Vec2 {
    // d = u1 e1 + u2 e2  ⇒  d × e2 = u1 n and e1 × d = u2 n, with n = e1 × e2.
    let n = e1.cross(e2);
    let n2 = n.length_squared();
    if !(n2 > 0.0 && n2.is_finite()) {
        return Vec2::ZERO;
    }
    let d = p - origin;
    Vec2::new(d.cross(e2).dot(n), e1.cross(d).dot(n)) / n2
}

/// The density `1 / measure` of a uniform distribution over a set of the given
/// measure (area, solid angle); zero where the set is empty or unbounded, so
/// that a degenerate shape never yields an infinite or NaN density.
#[inline]
pub(crate) fn uniform_pdf<M>(measure: f32) -> Pdf<M> {
    let density = measure.recip();
    if measure > 0.0 && density.is_finite() {
        Pdf::new(density)
    } else {
        Pdf::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::warp::triangle::tests::{
        assert_unbiased_to_half_percent, cell_image_areas, grid, monte_carlo,
    };

    const ORIGIN: Vec3 = Vec3::new(0.5, -1.0, 2.0);
    const E1: Vec3 = Vec3::new(1.5, 0.3, -0.2);
    const E2: Vec3 = Vec3::new(-0.4, 0.8, 0.9);

    #[test]
    fn every_cell_of_the_square_maps_to_an_equal_share_of_the_area() {
        // The map is bilinear in each cell, so a cell's image is the planar
        // quadrilateral of its corners; each must have probability 1/n².
        let n = 32;
        let pdf = parallelogram_pdf(E1, E2).value() as f64;
        let areas = cell_image_areas(n, |u| sample_parallelogram(u, ORIGIN, E1, E2));
        let total: f64 = areas.iter().map(|a| a * pdf).sum();
        assert!((total - 1.0).abs() < 1e-5, "∫ pdf dA = {total}");
        for a in areas {
            assert!(
                (a * pdf * (n * n) as f64 - 1.0).abs() < 1e-3,
                "cell probability {a}"
            );
        }
    }

    #[test]
    fn invert_undoes_sample() {
        // Exact linear algebra up to f32 rounding of points of size ~3.
        for u in grid(16) {
            let p = sample_parallelogram(u, ORIGIN, E1, E2);
            let back = invert_parallelogram(p, ORIGIN, E1, E2);
            assert!((back - u).abs().max_element() < 1e-5, "{u} → {back}");
        }
        // A point off the plane inverts to its projection.
        let normal = E1.cross(E2).normalize();
        let off = sample_parallelogram(Vec2::new(0.3, 0.6), ORIGIN, E1, E2) + 0.7 * normal;
        let back = invert_parallelogram(off, ORIGIN, E1, E2);
        assert!((back - Vec2::new(0.3, 0.6)).abs().max_element() < 1e-5);
    }

    #[test]
    fn linear_function_integrates_to_area_times_centre_value() {
        // ∫ (α + β·q) dA = area · (α + β·centre) for a linear integrand.
        let (alpha, beta) = (0.7, Vec3::new(0.4, -1.1, 0.6));
        let f = |q: Vec3| alpha + beta.dot(q) as f64;
        let pdf = parallelogram_pdf(E1, E2).value() as f64;
        let centre = ORIGIN + 0.5 * (E1 + E2);
        let exact = f(centre) / pdf;
        let estimate = monte_carlo(11, 20_000, |u| {
            f(sample_parallelogram(u, ORIGIN, E1, E2)) / pdf
        });
        assert_unbiased_to_half_percent("parallelogram, linear integrand", estimate, exact, exact);
    }

    #[test]
    fn degenerate_parallelograms_have_zero_density() {
        assert_eq!(parallelogram_pdf(E1, 2.0 * E1), Pdf::ZERO);
        assert_eq!(parallelogram_pdf(Vec3::ZERO, E2), Pdf::ZERO);
        assert_eq!(invert_parallelogram(ORIGIN, ORIGIN, E1, -E1), Vec2::ZERO);
        assert_eq!(uniform_pdf::<Area>(f32::NAN), Pdf::ZERO);
        assert_eq!(uniform_pdf::<Area>(f32::INFINITY), Pdf::ZERO);
    }
}
