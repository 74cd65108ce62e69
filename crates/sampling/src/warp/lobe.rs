//! The `cos^m θ` lobe of Phong exponent `m` and Blinn-Phong half-vector
//! reflection sampling, with their pdfs.
//!
//! Lobes work in `1 − cos θ` (see [`super::sphere`]): `cos^m θ` of a sharp
//! lobe is `exp(m · ln(1 − (1 − cos θ)))`, exact where `powf` of a rounded
//! `cos θ` is not.

use std::f32::consts::{FRAC_1_PI, TAU};

use glam::{Vec2, Vec3};

use super::sphere::{direction_from_one_minus_cos, one_minus_cos_theta, unit_azimuth};
use crate::frame::Frame;
use crate::pdf::{Pdf, SolidAngle};

/// `(m + 1)/(2π) cos^m θ` at `1 − cos θ = one_minus_cos`; zero for
/// `cos θ ≤ 0` and for exponents `m ≤ −1`, whose lobe is not normalisable.
#[inline]
fn lobe_density(one_minus_cos: f32, exponent: f32) -> Pdf<SolidAngle> {
    if one_minus_cos < 1.0 && exponent > -1.0 {
        let cos_power = (exponent * (-one_minus_cos).ln_1p()).exp();
        Pdf::new((exponent + 1.0) * 0.5 * FRAC_1_PI * cos_power)
    } else {
        Pdf::ZERO
    }
}

/// A direction of the lobe `∝ cos^m θ` around `+z`, `m = exponent ≥ 0`:
/// `φ = 2π u₁`, `cos θ = u₂^(1/(m+1))`, the inverse of the CDF `cos^(m+1) θ`.
/// Exponent 0 is the uniform hemisphere, 1 the cosine-weighted one.
#[inline]
pub fn sample_cosine_power(u: Vec2, exponent: f32) -> Vec3 {
    // 1 − u₂^(1/(m+1)) = −expm1(ln u₂ / (m + 1)), exact for sharp lobes.
    let one_minus_cos = -(u.y.ln() / (exponent + 1.0)).exp_m1();
    direction_from_one_minus_cos(one_minus_cos, TAU * u.x)
}

/// The density of [`sample_cosine_power`]: `(m + 1)/(2π) cos^m θ` on the
/// upper hemisphere.
#[inline]
pub fn cosine_power_pdf(w: Vec3, exponent: f32) -> Pdf<SolidAngle> {
    lobe_density(one_minus_cos_theta(w), exponent)
}

/// The point of `[0, 1]²` that [`sample_cosine_power`] maps to `w`:
/// `(φ / 2π, cos^(m+1) θ)`.
#[inline]
pub fn invert_cosine_power(w: Vec3, exponent: f32) -> Vec2 {
    let log_cos = (-one_minus_cos_theta(w).min(1.0)).ln_1p();
    Vec2::new(
        unit_azimuth(w),
        ((exponent + 1.0) * log_cos).exp().clamp(0.0, 1.0),
    )
}

/// A direction of the lobe `∝ cos^m θ` around the unit vector `axis` (e.g.
/// Phong's lobe around the mirror direction): [`sample_cosine_power`] in
/// [`Frame::from_z`]`(axis)`. Invert with [`invert_cosine_power`] of the
/// direction in that frame.
#[inline]
pub fn sample_cosine_power_around(u: Vec2, axis: Vec3, exponent: f32) -> Vec3 {
    Frame::from_z(axis).to_world(sample_cosine_power(u, exponent))
}

/// The density of [`sample_cosine_power_around`]: `(m + 1)/(2π) cos^m θ`
/// with `θ` the angle to `axis`, where `1 − cos θ = |w − axis|² / 2`.
#[inline]
pub fn cosine_power_around_pdf(w: Vec3, axis: Vec3, exponent: f32) -> Pdf<SolidAngle> {
    lobe_density(0.5 * (w - axis).length_squared(), exponent)
}

/// Blinn-Phong half-vector sampling: `h` from the `cos^m` lobe around `+z`,
/// then `ωi = 2(ωo·h)h − ωo`, the reflection of `wo` about `h`. `ωi` may lie
/// below the horizon; it is returned anyway (its BRDF value is zero there).
#[inline]
pub fn sample_blinn_phong_reflection(u: Vec2, wo: Vec3, exponent: f32) -> Vec3 {
    let h = sample_cosine_power(u, exponent);
    2.0 * wo.dot(h) * h - wo
}

/// The density of [`sample_blinn_phong_reflection`]:
/// `pdf_h(h) / (4 |ωo·h|)` with `h = normalize(ωo + ωi)`, from
/// `dωi = 4 |ωo·h| dωh` (Torrance & Sparrow 1967; Walter et al. 2007, eq. 14).
/// `h` and `−h` reflect `wo` to the same `wi`, and only the one with
/// `h.z > 0` can have been sampled, so `h` is taken on the upper side: a
/// grazing `wo` whose `ωo·h < 0` reflects below the horizon with this
/// density, and the pdf integrates to 1 over the whole sphere. Zero where
/// `h` is degenerate (`wi = −wo`) or on the horizon.
#[inline]
pub fn blinn_phong_reflection_pdf(wo: Vec3, wi: Vec3, exponent: f32) -> Pdf<SolidAngle> {
    let Some(h) = (wo + wi).try_normalize() else {
        return Pdf::ZERO;
    };
    let h = if h.z < 0.0 { -h } else { h };
    let cos_oh = wo.dot(h).abs();
    if cos_oh > 0.0 {
        Pdf::new(cosine_power_pdf(h, exponent).value() / (4.0 * cos_oh))
    } else {
        Pdf::ZERO
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_PI_2, PI};

    use super::super::sphere::testing::*;
    use super::*;

    const EXPONENTS: [f32; 6] = [0.0, 1.0, 2.0, 5.0, 20.0, 100.0];

    /// Outgoing directions: normal, 45° and grazing (80°) incidence.
    fn outgoing() -> [Vec3; 3] {
        [0.0f32, 45.0, 80.0].map(|deg| {
            let (s, c) = deg.to_radians().sin_cos();
            Vec3::new(s, 0.3 * s, c).normalize()
        })
    }

    fn tilted_axis() -> Vec3 {
        Vec3::new(0.4, -0.7, 0.3).normalize()
    }

    #[test]
    fn lobe_pdfs_integrate_to_one_on_their_hemisphere_and_zero_beyond() {
        for m in EXPONENTS.into_iter().chain([200.0]) {
            let density = |w| cosine_power_pdf(w, m).value() as f64;
            let upper = integrate_band(density, Vec3::Z, 0.0, FRAC_PI_2);
            assert!((upper - 1.0).abs() < 1e-3, "m = {m}: ∫ over Ω+ = {upper}");
            assert_eq!(
                integrate_band(density, Vec3::Z, FRAC_PI_2, PI),
                0.0,
                "m = {m}"
            );
        }
        let axis = tilted_axis();
        let around = |w| cosine_power_around_pdf(w, axis, 10.0).value() as f64;
        let upper = integrate_band(around, axis, 0.0, FRAC_PI_2);
        assert!((upper - 1.0).abs() < 1e-3, "around a tilted axis: {upper}");
        assert_eq!(integrate_band(around, axis, FRAC_PI_2, PI), 0.0);
        for m in [-1.0, -2.0, f32::NAN] {
            assert_eq!(cosine_power_pdf(Vec3::Z, m), Pdf::ZERO, "m = {m}");
        }
    }

    #[test]
    fn blinn_phong_pdf_integrates_to_one_over_the_sphere() {
        // Around −wo, where dωi = 4|ωo·h| dωh makes the pdf ∝ 1/sin θ.
        for wo in outgoing() {
            for m in [1.0, 10.0, 100.0] {
                let density = |wi| blinn_phong_reflection_pdf(wo, wi, m).value() as f64;
                let total = integrate_band(density, -wo, 0.0, PI);
                assert!((total - 1.0).abs() < 2e-3, "wo {wo}, m = {m}: {total}");
            }
        }
        assert_eq!(
            blinn_phong_reflection_pdf(Vec3::Z, -Vec3::Z, 10.0),
            Pdf::ZERO
        );
        // At the mirror direction h = n: pdf_h(n) / 4 = (m + 1)/(8π).
        let mirror = blinn_phong_reflection_pdf(Vec3::Z, Vec3::Z, 10.0).value();
        assert!((mirror - 11.0 / (8.0 * std::f32::consts::PI)).abs() < 1e-6);
    }

    #[test]
    fn inverses_undo_the_samples() {
        for m in EXPONENTS.into_iter().chain([1000.0]) {
            assert_round_trip(
                |u| sample_cosine_power(u, m),
                |w| invert_cosine_power(w, m),
                1e-5,
            );
        }
        let frame = Frame::from_z(tilted_axis());
        let sample = |u| sample_cosine_power_around(u, tilted_axis(), 10.0);
        assert_round_trip(
            sample,
            |w| invert_cosine_power(frame.to_local(w), 10.0),
            1e-5,
        );
    }

    #[test]
    fn samples_are_unit_directions_with_the_claimed_density() {
        for m in EXPONENTS {
            for u in edge_and_random_points(6) {
                let w = sample_cosine_power(u, m);
                assert!(
                    (w.length() - 1.0).abs() < 1e-6 && w.z >= 0.0,
                    "m = {m}: u {u} → {w}"
                );
                assert!(
                    u.y == 0.0 || cosine_power_pdf(w, m).is_positive(),
                    "m = {m}: u {u}"
                );
            }
            assert_pdf_is_inverse_jacobian(
                |u| sample_cosine_power(u, m),
                |w| cosine_power_pdf(w, m).value(),
                2e-3,
            );
        }
        let axis = tilted_axis();
        let around = |u| sample_cosine_power_around(u, axis, 10.0);
        assert_pdf_is_inverse_jacobian(
            around,
            |w| cosine_power_around_pdf(w, axis, 10.0).value(),
            2e-3,
        );
    }

    #[test]
    fn blinn_phong_samples_have_the_claimed_density_on_both_sides_of_the_horizon() {
        for wo in outgoing() {
            for m in [1.0, 20.0] {
                let sample = |u| sample_blinn_phong_reflection(u, wo, m);
                let pdf = |wi| blinn_phong_reflection_pdf(wo, wi, m).value();
                // Near the fold ωo·h = 0 the map turns faster than the step of
                // the differences: check where |ωo·h| > 0.05.
                for (u, ratio) in pdf_times_jacobian(sample, pdf) {
                    let cos_oh = wo.dot(sample_cosine_power(u, m)).abs();
                    assert!(
                        cos_oh < 0.05 || (ratio - 1.0).abs() < 2e-3,
                        "wo {wo}, m = {m}: u {u}, {ratio}"
                    );
                }
                // Samples with ωo·h < 0, whose normalize(ωo + ωi) is −h.
                let mut flipped = 0;
                for u in edge_and_random_points(7).skip(6) {
                    let wi = sample(u);
                    assert!(
                        (wi.length() - 1.0).abs() < 1e-5 && pdf(wi) > 0.0,
                        "wo {wo}: u {u} → {wi}"
                    );
                    flipped += ((wo + wi).z < 0.0) as u32;
                }
                // A grazing wo meets many back-facing h of the broad lobe.
                assert!(flipped > 0 || wo.z > 0.5 || m > 1.0, "wo {wo}, m = {m}");
            }
        }
    }

    #[test]
    fn monte_carlo_estimates_match_known_integrals() {
        let estimate = |label: &str, seed: u64, m: f32, power: i32| {
            let exact = 2.0 * PI / (power as f64 + 1.0); // ∫_Ω+ cos^p θ dω
            assert_estimate(label, seed, exact, |u| {
                let w = sample_cosine_power(u, m);
                (w.z as f64).powi(power) / cosine_power_pdf(w, m).value() as f64
            });
        };
        for (k, m) in EXPONENTS.into_iter().enumerate() {
            estimate(
                &format!("cos^{m} lobe, cos^(m+1)"),
                40 + k as u64,
                m,
                m as i32 + 1,
            );
        }
        // ∫ cos θ dω = π where the variance is finite: (m + 1)/(2π) cos^m with m < 3.
        for m in [0.0, 1.0, 2.0] {
            estimate(&format!("cos^{m} lobe, cos"), 50 + m as u64, m, 1);
        }
        // ∫_Ω+ cos θi dωi = π by Blinn-Phong reflection, whose f/pdf is bounded
        // on Ω+ for these wo; off normal incidence the m = 10 lobe leaves
        // cos/pdf a variance too heavy to see a 0.5 % bias (its χ² test sees
        // a 1 % density error).
        for (k, wo) in outgoing().into_iter().take(2).enumerate() {
            let exponents: &[f32] = if k == 0 { &[1.0, 10.0] } else { &[1.0] };
            for &m in exponents {
                assert_estimate(
                    &format!("Blinn-Phong wo {wo}, m = {m}"),
                    60 + k as u64,
                    PI,
                    |u| {
                        let wi = sample_blinn_phong_reflection(u, wo, m);
                        let pdf = blinn_phong_reflection_pdf(wo, wi, m).value() as f64;
                        // A direction of density 0 (h behind wo, in rounding)
                        // adds nothing; below the horizon, cos⁺ is 0 too.
                        if pdf > 0.0 {
                            wi.z.max(0.0) as f64 / pdf
                        } else {
                            0.0
                        }
                    },
                );
            }
        }
    }
}
