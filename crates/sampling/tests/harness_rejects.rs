//! Proof that the χ² harness of `sampling::gof` can fail: real warps checked
//! against plausible but wrong pdfs are rejected far below any significance
//! level a test would use, while the same warp against its own pdf passes.

use std::f64::consts::PI;

use sampling::gof::{ChiSquareConfig, ChiSquareOutcome, SphereGrid, chi_square_sphere};
use sampling::warp::{
    blinn_phong_reflection_pdf, cosine_hemisphere_pdf, cosine_power_pdf,
    sample_blinn_phong_reflection, sample_cosine_hemisphere, sample_cosine_power, sample_theta_phi,
    theta_phi_pdf,
};
use sampling::{Vec2, Vec3};

/// A wrong pdf must come out below this p-value: 250 times below the per-test
/// level of `chi_square_warps.rs` (α = 0.01 Šidák-split over its ~40 tests,
/// ≈ 2.4·10⁻⁴), so a rejection is no borderline call.
const REJECT_BELOW: f64 = 1e-6;

/// The level at which the right pdf of each case must pass.
const ALPHA: f64 = 0.01;

const CONFIG: ChiSquareConfig = ChiSquareConfig {
    samples: 250_000,
    seed: 0x5EED,
};

/// The density of the cos^m lobe around `z`, `(m + 1)/(2π) cos^m θ` on the
/// upper hemisphere, written here independently of the crate's.
fn cosine_lobe(m: f64) -> impl Fn(Vec3) -> f64 {
    move |w| {
        if w.z > 0.0 {
            (m + 1.0) / (2.0 * PI) * (w.z as f64).powf(m)
        } else {
            0.0
        }
    }
}

/// Runs `sample` against `right` (must pass) and `wrong` (must be rejected).
fn assert_rejected(
    label: &str,
    sample: impl Fn(Vec2) -> Vec3,
    right: impl Fn(Vec3) -> f64,
    wrong: impl Fn(Vec3) -> f64,
) -> ChiSquareOutcome {
    let grid = SphereGrid::whole(100, 50);
    let control = chi_square_sphere(&sample, right, &grid, &CONFIG);
    eprintln!("{label}, right pdf: {control}");
    assert!(control.passes(ALPHA), "{label}, right pdf: {control}");
    let outcome = chi_square_sphere(&sample, wrong, &grid, &CONFIG);
    eprintln!("{label}, wrong pdf: {outcome}");
    assert!(
        outcome.p_value < REJECT_BELOW && !outcome.passes(ALPHA),
        "{label}, wrong pdf: {outcome}"
    );
    outcome
}

#[test]
fn the_regular_theta_phi_map_is_not_uniform() {
    assert_rejected(
        "θ = π/2 u₁, φ = 2π u₂ against 1/2π",
        sample_theta_phi,
        |w| theta_phi_pdf(w).value() as f64,
        |w| if w.z > 0.0 { 1.0 / (2.0 * PI) } else { 0.0 },
    );
}

#[test]
fn a_cosine_warp_is_not_a_cosine_squared_lobe() {
    assert_rejected(
        "cosine warp against 3/(2π) cos²θ",
        sample_cosine_hemisphere,
        |w| cosine_hemisphere_pdf(w).value() as f64,
        cosine_lobe(2.0),
    );
}

#[test]
fn a_slightly_wrong_exponent_is_seen() {
    // cos^20 sampled, cos^22 claimed: the densities differ by under 10 % over
    // most of the lobe (χ² divergence ≈ 0.009).
    assert_rejected(
        "cos^20 lobe against cos^22",
        |u| sample_cosine_power(u, 20.0),
        |w| cosine_power_pdf(w, 20.0).value() as f64,
        cosine_lobe(22.0),
    );
}

#[test]
fn a_half_vector_pdf_is_not_a_reflected_direction_pdf() {
    // Reflecting h ~ cos^m θh about ωo has density pdf_h(h) / (4 |ωo·h|)
    // (DESIGN.md §1.1); forgetting the Jacobian leaves pdf_h(h(ωi)).
    let m = 10.0;
    let wo = Vec3::new(0.5, 0.0, 0.75f32.sqrt());
    let half_vector_pdf = |wi: Vec3| cosine_lobe(m as f64)((wo + wi).normalize());
    let sample = |u| sample_blinn_phong_reflection(u, wo, m);
    let right = |wi| blinn_phong_reflection_pdf(wo, wi, m).value() as f64;
    let raw = assert_rejected(
        "Blinn-Phong, pdf_h as the density of ωi",
        sample,
        right,
        half_vector_pdf,
    );
    // Renormalised, the wrong pdf is still the wrong shape.
    let scale = 1.0 / raw.integral;
    let renormalised = |wi| scale * half_vector_pdf(wi);
    let outcome = assert_rejected(
        "Blinn-Phong, pdf_h renormalised",
        sample,
        right,
        renormalised,
    );
    assert!((outcome.integral - 1.0).abs() < 1e-6, "{outcome}");
}

/// The power that [`ChiSquareOutcome::detectable_error`] claims is the
/// power the harness has: cosine samples tested against the cosine density
/// perturbed by `1 ± ε` in alternate φ columns of the grid (zero mean,
/// relative RMS error ε in every cell) with ε the detectable error at power
/// 0.9 are rejected in about 90 % of 64 independent runs (a binomial 4σ
/// band, [0.75, 1]), and the exact density in about α of them (at most 6 of
/// 64 at α = 0.02).
#[test]
fn a_density_error_of_the_detectable_size_is_rejected_with_the_stated_power() {
    const RUNS: u64 = 64;
    const ALPHA: f64 = 0.02;
    let grid = SphereGrid::cap(Vec3::Z, 0.0, 16, 8);
    let config = |seed| ChiSquareConfig {
        samples: 40_000,
        seed: 0xA11 + seed,
    };
    let cosine = |w: Vec3| cosine_hemisphere_pdf(w).value() as f64;
    let probe = chi_square_sphere(sample_cosine_hemisphere, cosine, &grid, &config(0));
    let epsilon = probe.detectable_error(ALPHA, 0.9);
    let perturbed = move |w: Vec3| {
        let phi = f64::from(w.y).atan2(f64::from(w.x)).rem_euclid(2.0 * PI);
        let column = (phi / (2.0 * PI) * 16.0) as u32;
        let sign = if column.is_multiple_of(2) { 1.0 } else { -1.0 };
        cosine(w) * (1.0 + sign * epsilon)
    };
    let rejections = |pdf: &(dyn Fn(Vec3) -> f64 + Sync)| {
        (0..RUNS)
            .filter(|&seed| {
                let outcome =
                    chi_square_sphere(sample_cosine_hemisphere, pdf, &grid, &config(seed));
                outcome.p_value < ALPHA
            })
            .count()
    };
    let (caught, false_alarms) = (rejections(&perturbed), rejections(&cosine));
    eprintln!(
        "ε = {epsilon:.4} ({} dof): rejected {caught} of {RUNS}; exact density rejected {false_alarms}",
        probe.degrees_of_freedom
    );
    assert!(
        caught >= 48,
        "only {caught} of {RUNS} caught at ε = {epsilon}"
    );
    assert!(false_alarms <= 6, "{false_alarms} of {RUNS} false alarms");
}
