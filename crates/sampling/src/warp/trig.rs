//! f64 `sin_cos` and `atan2` for the spherical-rectangle warp, at about 40 %
//! of the instructions of libm's general ones (which handle any range, NaN,
//! infinities and signed zeros; callgrind, 108 against 278 per MIS sample):
//! fdlibm's minimax kernels (Sun Microsystems 1993, `k_sin.c`, `k_cos.c`,
//! `s_atan.c`; freely distributable) behind the argument reductions that the
//! warp's inputs need. `sin_cos` stays within 2⁻⁵² of libm, `atan2` within
//! 2 ulps (tests below).

// The coefficients as fdlibm prints them (21 digits; each rounds to the f64
// that fdlibm's hex comments give).
#![allow(clippy::excessive_precision)]

use std::f64::consts::{self, FRAC_2_PI};

/// `sin` on `[−π/4, π/4]`: `r + r³ (S0 + r² (S1 + …))`.
const SIN: [f64; 6] = [
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
];
/// `cos` on `[−π/4, π/4]`: `1 − r²/2 + r⁴ (C0 + r² (C1 + …))`.
const COS: [f64; 6] = [
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
];
/// `atan` on `[−7/16, 7/16]`: `t − t (z A0 + z² A1 + …)`, `z = t²`.
const ATAN: [f64; 11] = [
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
];
/// `atan(1/2)`, `π/4`, `π/2` and `π` as high parts (the nearest f64) and
/// the low parts that they lack.
const ATAN_HALF: (f64, f64) = (4.63647609000806093515e-01, 2.26987774529616870924e-17);
const FRAC_PI_4: (f64, f64) = (consts::FRAC_PI_4, 3.06161699786838301793e-17);
const FRAC_PI_2: (f64, f64) = (consts::FRAC_PI_2, 6.12323399573676603587e-17);
const PI: (f64, f64) = (consts::PI, 1.22464679914735317723e-16);
/// π/2 for the reduction of `sin_cos`: 33 bits, so `k · hi` is exact for the
/// quadrants `k ≤ 4`, and the rest.
const REDUCTION: (f64, f64) = (1.57079632673412561417e+00, 6.07710050650619224932e-11);

/// `(sin x, cos x)` for `x ∈ [0, 2π]`: `x = k π/2 + r`, `|r| ≤ π/4`.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    // The nearest quadrant, x ≥ 0 (truncation of x·2/π + 1/2).
    let k = (x * FRAC_2_PI + 0.5) as i32;
    let kf = f64::from(k);
    let r = (x - kf * REDUCTION.0) - kf * REDUCTION.1;
    let z = r * r;
    let p = SIN[1] + z * (SIN[2] + z * (SIN[3] + z * (SIN[4] + z * SIN[5])));
    let sin = r + z * r * (SIN[0] + z * p);
    // 1 − z/2 with its rounding error carried (k_cos.c).
    let q = z * (COS[0] + z * (COS[1] + z * (COS[2] + z * (COS[3] + z * (COS[4] + z * COS[5])))));
    let (half, w) = (0.5 * z, 1.0 - 0.5 * z);
    let cos = w + (((1.0 - w) - half) + z * q);
    match k & 3 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

/// `atan2(y, x)` for finite `(x, y) ≠ 0` (NaN otherwise), in `[−π, π]`:
/// `atan(min/max)` of the magnitudes in `[0, π/4]`, reflected to the octant.
/// One `atan_unit` for both cases, always inlined into the one caller (the
/// spherical rectangle's solid angle): out of line, the call cost 3–4
/// instructions per light sample.
#[inline(always)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    let (ay, ax) = (y.abs(), x.abs());
    let below = ay <= ax;
    let t = if below { ay / ax } else { ax / ay };
    let angle = atan_unit(t);
    let angle = if below {
        angle
    } else {
        (FRAC_PI_2.0 - angle) + FRAC_PI_2.1
    };
    let angle = if x < 0.0 {
        (PI.0 - angle) + PI.1
    } else {
        angle
    };
    angle.copysign(y)
}

/// `atan t` for `t ∈ [0, 1]`, reduced to `[−7/16, 7/16]` by
/// `atan t = atan c + atan((t − c)/(1 + c t))` with `c = 1/2` or `1` (s_atan.c).
#[inline]
fn atan_unit(t: f64) -> f64 {
    let (t, (high, low)) = if t < 7.0 / 16.0 {
        (t, (0.0, 0.0))
    } else if t < 11.0 / 16.0 {
        ((2.0 * t - 1.0) / (2.0 + t), ATAN_HALF)
    } else {
        ((t - 1.0) / (t + 1.0), FRAC_PI_4)
    };
    let z = t * t;
    let w = z * z;
    // Odd and even coefficients apart, as in s_atan.c.
    let odd = z
        * (ATAN[0] + w * (ATAN[2] + w * (ATAN[4] + w * (ATAN[6] + w * (ATAN[8] + w * ATAN[10])))));
    let even = w * (ATAN[1] + w * (ATAN[3] + w * (ATAN[5] + w * (ATAN[7] + w * ATAN[9]))));
    high - ((t * (odd + even) - low) - t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |a − b| in units of the last place of b.
    fn ulps(a: f64, b: f64) -> f64 {
        let unit = f64::EPSILON * b.abs().max(f64::MIN_POSITIVE);
        (a - b).abs() / unit
    }

    #[test]
    fn sin_cos_agrees_with_libm_on_zero_to_two_pi() {
        // Absolute error against libm (the warp needs absolute accuracy: it
        // turns these by e^{ik}), at most 2⁻⁵² ≈ 1 ulp of 1, on a grid of
        // 2⁻¹⁶ of the range plus the quadrant boundaries.
        let n = 1 << 16;
        let boundaries = (0..=4).map(|k| f64::from(k) * std::f64::consts::FRAC_PI_2);
        let grid = (0..=n).map(|i| f64::from(i) / f64::from(n) * std::f64::consts::TAU);
        let mut worst = 0.0f64;
        for x in grid.chain(boundaries).chain([0.785, 2.356, 3.927, 5.498]) {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            worst = worst.max((s - ls).abs()).max((c - lc).abs());
        }
        assert!(worst <= f64::EPSILON, "worst absolute error {worst:e}");
    }

    #[test]
    fn atan2_agrees_with_libm_in_every_octant() {
        // Within 2 ulps of libm, angles over the circle and magnitudes from
        // 10⁻³⁰⁰ to 10³⁰⁰, tiny angles (the solid angle of tiny rectangles) included.
        let mut worst = 0.0f64;
        for i in 0..4096 {
            let theta =
                (f64::from(i) + 0.5) / 4096.0 * std::f64::consts::TAU - std::f64::consts::PI;
            for scale in [1e-300, 1e-3, 1.0, 7.0, 1e300] {
                let (y, x) = (scale * theta.sin(), scale * theta.cos());
                worst = worst.max(ulps(atan2(y, x), y.atan2(x)));
            }
        }
        for (y, x) in [
            (1e-20, 1.0),
            (1.0, 1e-20),
            (1e-20, -1.0),
            (-1e-20, -1.0),
            (1.0, 1.0),
            (0.5, 1.0),
        ] {
            worst = worst.max(ulps(atan2(y, x), y.atan2(x)));
        }
        assert!(worst <= 2.0, "worst error {worst} ulps");
    }
}
