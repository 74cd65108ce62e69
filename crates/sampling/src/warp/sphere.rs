//! Uniform warps onto the unit sphere of directions and onto a sphere's
//! surface, and the spherical-coordinate helpers every direction warp shares.
//!
//! Directions are built from `(1 − cos θ, φ)` rather than from `cos θ`: near
//! the pole `cos θ` rounds to a handful of `f32` values while `1 − cos θ`
//! keeps full precision, which is what makes tiny cones and sharp lobes sample
//! every angle, not a few quantised rings.

use std::f32::consts::{FRAC_1_PI, TAU};

use glam::{Vec2, Vec3};

use crate::pdf::{Area, Pdf, SolidAngle};

/// The unit direction at polar angle θ from `+z` and azimuth φ from `+x`
/// toward `+y`: `(sin θ cos φ, sin θ sin φ, cos θ)`.
#[inline]
pub(crate) fn spherical_direction(sin_theta: f32, cos_theta: f32, phi: f32) -> Vec3 {
    let (sin_phi, cos_phi) = phi.sin_cos();
    Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta)
}

/// The unit direction with `1 − cos θ = one_minus_cos` (in `[0, 2]`) and
/// azimuth `phi`; `sin²θ = (1 − cos θ)(1 + cos θ)` avoids the cancellation of
/// `1 − cos²θ` at both poles.
#[inline]
pub(crate) fn direction_from_one_minus_cos(one_minus_cos: f32, phi: f32) -> Vec3 {
    let sin_theta = (one_minus_cos * (2.0 - one_minus_cos)).max(0.0).sqrt();
    spherical_direction(sin_theta, 1.0 - one_minus_cos, phi)
}

/// `1 − cos θ` of the unit direction `w`, the inverse of
/// [`direction_from_one_minus_cos`]: `(x² + y²) / (1 + z)` on the upper
/// hemisphere, where `1 − z` would cancel, and `1 − z` below it.
#[inline]
pub(crate) fn one_minus_cos_theta(w: Vec3) -> f32 {
    if w.z > 0.0 {
        (w.x * w.x + w.y * w.y) / (1.0 + w.z)
    } else {
        1.0 - w.z
    }
}

/// The azimuth of `w` as a fraction of a turn, `φ / 2π ∈ [0, 1)`: the inverse
/// of `φ = 2π u`. Zero on the `+x` half-plane and on the `z` axis.
#[inline]
pub(crate) fn unit_azimuth(w: Vec3) -> f32 {
    let turns = w.y.atan2(w.x) * (0.5 * FRAC_1_PI); // in (−½, ½]
    let turns = if turns < 0.0 { turns + 1.0 } else { turns };
    // A tiny negative azimuth rounds up to a full turn, which is φ = 0.
    if turns < 1.0 { turns } else { 0.0 }
}

/// A uniform direction on the unit sphere: `z = 1 − 2u₁`, `φ = 2π u₂`
/// (Archimedes: `z` is uniform on a sphere).
#[inline]
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    direction_from_one_minus_cos(2.0 * u.x, TAU * u.y)
}

/// The density of [`sample_uniform_sphere`]: `1 / 4π` everywhere.
#[inline]
pub fn uniform_sphere_pdf() -> Pdf<SolidAngle> {
    Pdf::new(0.25 * FRAC_1_PI)
}

/// The point of `[0, 1]²` that [`sample_uniform_sphere`] maps to the unit
/// direction `w`: `u₁ = (1 − z) / 2`, `u₂ = φ / 2π`.
#[inline]
pub fn invert_uniform_sphere(w: Vec3) -> Vec2 {
    Vec2::new((0.5 * (1.0 - w.z)).clamp(0.0, 1.0), unit_azimuth(w))
}

/// A uniform point on the surface of the sphere of centre `center` and radius
/// `radius`: `center + radius · ω` with `ω` from [`sample_uniform_sphere`].
#[inline]
pub fn sample_sphere_surface(u: Vec2, center: Vec3, radius: f32) -> Vec3 {
    center + radius * sample_uniform_sphere(u)
}

/// The area density of [`sample_sphere_surface`]: `1 / (4π r²)`; zero for a
/// radius that is not positive or whose area is not representable.
#[inline]
pub fn sphere_surface_pdf(radius: f32) -> Pdf<Area> {
    let density = 0.25 * FRAC_1_PI / (radius * radius);
    if radius > 0.0 && density.is_finite() {
        Pdf::new(density)
    } else {
        Pdf::ZERO
    }
}

/// The point of `[0, 1]²` that [`sample_sphere_surface`] maps to the surface
/// point `p`. A degenerate sphere (zero radius, `p` at the centre) gives the
/// preimage of the equator's `φ = 0`, not NaN.
#[inline]
pub fn invert_sphere_surface(p: Vec3, center: Vec3, radius: f32) -> Vec2 {
    invert_uniform_sphere(((p - center) / radius).normalize_or_zero())
}

/// Quadrature and Monte Carlo helpers shared by the tests of every warp.
#[cfg(test)]
pub(crate) mod testing {
    use std::f64::consts::TAU;

    use glam::{DVec3, Vec2, Vec3};

    use crate::frame::Frame;
    use crate::rng::SampleStream;

    /// Cells per axis of the quadratures.
    const CELLS: usize = 400;

    /// `∫ f dω` over the band of polar angles `θ ∈ [theta_lo, theta_hi]`
    /// around `axis`: midpoint rule on a 400 × 400 grid of `(θ, φ)` with the
    /// Jacobian `sin θ`, which stays accurate for densities singular at the
    /// pole (`∝ 1 / sin θ`). Put band edges on the pdf's discontinuities.
    pub fn integrate_band(
        f: impl Fn(Vec3) -> f64,
        axis: Vec3,
        theta_lo: f64,
        theta_hi: f64,
    ) -> f64 {
        let frame = Frame::from_z(axis);
        let (d_theta, d_phi) = ((theta_hi - theta_lo) / CELLS as f64, TAU / CELLS as f64);
        let mut sum = 0.0;
        for i in 0..CELLS {
            let theta = theta_lo + (i as f64 + 0.5) * d_theta;
            let (sin_theta, cos_theta) = theta.sin_cos();
            for j in 0..CELLS {
                let (sin_phi, cos_phi) = ((j as f64 + 0.5) * d_phi).sin_cos();
                let local = DVec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta);
                sum += f(frame.to_world(local.as_vec3())) * sin_theta;
            }
        }
        sum * d_theta * d_phi
    }

    /// Mean and standard error `s / √n` of `g(u)` over `n` points `u` of the
    /// streams `(seed, 0, 0..n)`; `s²` by Welford's update.
    pub fn mean_and_standard_error(n: u32, seed: u64, g: impl Fn(Vec2) -> f64) -> (f64, f64) {
        let (mut mean, mut m2) = (0.0, 0.0);
        for k in 0..n {
            let x = g(SampleStream::new(seed, 0, k).next_2d());
            let delta = x - mean;
            mean += delta / (k + 1) as f64;
            m2 += delta * (x - mean);
        }
        (mean, (m2 / (n - 1) as f64 / n as f64).sqrt())
    }

    /// Asserts that the estimate of `exact` by `g` is within 4 standard
    /// errors, plus `1e-5 · |exact|` of `f32` rounding for the estimators
    /// whose variance is zero; the points are `2¹⁴, 2¹⁶, …` until the
    /// estimate sees a 0.5 % bias with probability 0.9
    /// ([`crate::warp::triangle::tests::MAX_RELATIVE_SE`]), which it must.
    pub fn assert_estimate(label: &str, seed: u64, exact: f64, g: impl Fn(Vec2) -> f64) {
        let bound = crate::warp::triangle::tests::MAX_RELATIVE_SE * exact.abs();
        let mut n = 1 << 14;
        let (mut mean, mut se) = mean_and_standard_error(n, seed, &g);
        while se > bound && n < 1 << 24 {
            n <<= 2;
            (mean, se) = mean_and_standard_error(n, seed, &g);
        }
        assert!(
            se <= bound,
            "{label}: SE {se} cannot see a 0.5 % bias of {exact}"
        );
        let tolerance = 4.0 * se + 1e-5 * exact.abs();
        assert!(
            (mean - exact).abs() <= tolerance,
            "{label}: {mean} vs {exact} (se {se})"
        );
    }

    /// The midpoints of an `n × n` grid of cells of `[0, 1)²`, shifted by
    /// `offset` cells (`0.5` for the centres); they avoid the seams `u = 0`.
    pub fn grid(n: u32, offset: Vec2) -> impl Iterator<Item = Vec2> {
        (0..n * n).map(move |k| (Vec2::new((k % n) as f32, (k / n) as f32) + offset) / n as f32)
    }

    /// The corners and centre of `[0, 1)²` (`1⁻` is the largest value of
    /// [`SampleStream::next_f32`]), then 4096 random points.
    pub fn edge_and_random_points(seed: u64) -> impl Iterator<Item = Vec2> {
        let top = 1.0 - f32::EPSILON / 2.0;
        let edges = [
            (0.0, 0.0),
            (0.0, top),
            (top, 0.0),
            (top, top),
            (0.5, 0.5),
            (0.0, 0.5),
        ];
        edges
            .into_iter()
            .map(Vec2::from)
            .chain((0..4096).map(move |k| SampleStream::new(seed, 1, k).next_2d()))
    }

    /// Asserts `|invert(sample(u)) − u| ≤ tolerance` on a 32 × 32 grid of cell
    /// centres.
    pub fn assert_round_trip<T>(
        sample: impl Fn(Vec2) -> T,
        invert: impl Fn(T) -> Vec2,
        tolerance: f32,
    ) {
        for u in grid(32, Vec2::splat(0.5)) {
            let back = invert(sample(u));
            assert!(
                (back - u).abs().max_element() <= tolerance,
                "u {u} came back as {back}"
            );
        }
    }

    /// `pdf(sample(u)) · |∂x/∂u₁ × ∂x/∂u₂|`, which is 1 where the pdf is the
    /// warp's inverse Jacobian determinant, by central differences of step
    /// `1e-3` on a 16 × 16 grid placed off the seams and the diagonals of
    /// `[0, 1)²` (where some warps have kinks).
    pub fn pdf_times_jacobian(
        sample: impl Fn(Vec2) -> Vec3,
        pdf: impl Fn(Vec3) -> f32,
    ) -> impl Iterator<Item = (Vec2, f64)> {
        const H: f32 = 1e-3;
        grid(16, Vec2::new(0.3, 0.6)).map(move |u| {
            let diff = |e: Vec2| {
                (sample(u + H * e).as_dvec3() - sample(u - H * e).as_dvec3()) / (2.0 * H as f64)
            };
            (
                u,
                pdf(sample(u)) as f64 * diff(Vec2::X).cross(diff(Vec2::Y)).length(),
            )
        })
    }

    /// Asserts that [`pdf_times_jacobian`] is 1 within `relative` everywhere.
    pub fn assert_pdf_is_inverse_jacobian(
        sample: impl Fn(Vec2) -> Vec3,
        pdf: impl Fn(Vec3) -> f32,
        relative: f64,
    ) {
        for (u, ratio) in pdf_times_jacobian(sample, pdf) {
            assert!(
                (ratio - 1.0).abs() <= relative,
                "u {u}: pdf × |Jacobian| = {ratio}"
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::testing::*;
    use super::*;

    const CENTER: Vec3 = Vec3::new(1.0, -2.0, 3.0);

    #[test]
    fn helpers_keep_precision_near_the_pole_and_invert_each_other() {
        // At θ = 1e-4, cos θ rounds to 1 in f32 but 1 − cos θ = 5e-9 does not.
        let w = direction_from_one_minus_cos(5e-9, 1.0);
        assert!(
            (w.truncate().length() as f64 - 1e-4).abs() < 1e-9,
            "sin θ of {w}"
        );
        assert!((one_minus_cos_theta(w) / 5e-9 - 1.0).abs() < 1e-5);
        for v in [0.0, 1e-7, 0.3, 1.0, 1.7, 2.0] {
            for phi in [0.0f32, 1.0, 3.0, 4.0, 6.0] {
                let w = direction_from_one_minus_cos(v, phi);
                assert!((w.length() - 1.0).abs() < 1e-6);
                assert!((one_minus_cos_theta(w) - v).abs() <= 1e-6 * v.max(1e-3));
                if v > 0.0 && v < 2.0 {
                    assert!((unit_azimuth(w) - phi / TAU).abs() < 1e-6, "φ {phi}, v {v}");
                }
            }
        }
        // Just below a full turn stays below 1; what rounds up to it becomes 0.
        assert_eq!(
            unit_azimuth(Vec3::new(1.0, -3e-7, 0.0)),
            1.0 - f32::EPSILON / 2.0
        );
        assert_eq!(unit_azimuth(Vec3::new(1.0, -1e-9, 0.0)), 0.0);
    }

    #[test]
    fn pdfs_integrate_to_one() {
        let sphere = integrate_band(|_| uniform_sphere_pdf().value() as f64, Vec3::Z, 0.0, PI);
        assert!((sphere - 1.0).abs() < 1e-4, "uniform sphere: {sphere}");
        for radius in [0.25f32, 1.0, 3.0] {
            // dA = r² dω on the sphere of radius r.
            let r2 = (radius * radius) as f64;
            let surface = integrate_band(
                |_| sphere_surface_pdf(radius).value() as f64 * r2,
                Vec3::Z,
                0.0,
                PI,
            );
            assert!(
                (surface - 1.0).abs() < 1e-4,
                "sphere surface r = {radius}: {surface}"
            );
        }
        for radius in [0.0, -1.0, 1e-30, f32::NAN] {
            assert_eq!(sphere_surface_pdf(radius), Pdf::ZERO, "radius {radius}");
        }
    }

    #[test]
    fn inverses_undo_the_samples() {
        assert_round_trip(sample_uniform_sphere, invert_uniform_sphere, 2e-6);
        assert_round_trip(
            |u| sample_sphere_surface(u, CENTER, 2.5),
            |p| invert_sphere_surface(p, CENTER, 2.5),
            2e-6,
        );
        assert_eq!(
            invert_sphere_surface(CENTER, CENTER, 0.0),
            Vec2::new(0.5, 0.0)
        );
    }

    #[test]
    fn samples_lie_on_the_sphere_and_match_the_jacobian() {
        for u in edge_and_random_points(1) {
            assert!(
                (sample_uniform_sphere(u).length() - 1.0).abs() < 1e-6,
                "u {u}"
            );
            let p = sample_sphere_surface(u, CENTER, 2.5);
            assert!(((p - CENTER).length() - 2.5).abs() < 1e-5, "u {u}");
        }
        assert_pdf_is_inverse_jacobian(
            sample_uniform_sphere,
            |_| uniform_sphere_pdf().value(),
            1e-3,
        );
        let surface = |u| sample_sphere_surface(u, CENTER, 2.5);
        assert_pdf_is_inverse_jacobian(surface, |_| sphere_surface_pdf(2.5).value(), 1e-3);
    }

    #[test]
    fn monte_carlo_estimates_match_known_integrals() {
        // ∫_S² max(cos θ, 0) dω = π.
        assert_estimate("sphere, max(cos θ, 0)", 2, PI, |u| {
            let w = sample_uniform_sphere(u);
            w.z.max(0.0) as f64 / uniform_sphere_pdf().value() as f64
        });
        // ∫ (z − c_z)² dA = 4π r⁴ / 3 over the sphere of radius r.
        let r = 2.5f64;
        assert_estimate("sphere surface, z²", 3, 4.0 * PI * r.powi(4) / 3.0, |u| {
            let z = (sample_sphere_surface(u, CENTER, r as f32) - CENTER).z as f64;
            z * z / sphere_surface_pdf(r as f32).value() as f64
        });
    }

    #[test]
    fn standard_error_shrinks_as_inverse_square_root_of_n() {
        // Least-squares slope of log se against log N over N = 2⁸ … 2¹⁶.
        let points: Vec<(f64, f64)> = (8..=16)
            .map(|k| {
                let (_, se) = mean_and_standard_error(1 << k, 10 + k as u64, |u| {
                    let w = sample_uniform_sphere(u);
                    w.z.max(0.0) as f64 / uniform_sphere_pdf().value() as f64
                });
                ((k as f64) * 2f64.ln(), se.ln())
            })
            .collect();
        let n = points.len() as f64;
        let (mx, my) = points
            .iter()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
        let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = points.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
        let slope = sxy / sxx;
        assert!((slope + 0.5).abs() < 0.05, "slope {slope}");
    }
}
