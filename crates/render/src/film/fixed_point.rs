//! The film's fixed point: a sample component x (f32) as the exact integers
//! round(x · 2^[`SUM_SHIFT`]) and round(x² · 2^[`SQUARE_SHIFT`]) that the
//! pixel sums add, computed from the float's bits in integer arithmetic (an
//! f64 → i128 cast gives the same numbers but is a slow library call), and
//! back to f64 when a pixel is read.
//!
//! A sample x (f32, per channel) adds round(x · 2^[`SUM_SHIFT`]) to an i128 Σx
//! and round(x² · 2^[`SQUARE_SHIFT`]) to an i128 Σx² (x and x² computed exactly
//! in f64; the scalings are powers of two, so only the final rounding is
//! inexact). With SUM_SHIFT = 64, SQUARE_SHIFT = 40 and |x| ≤ 2^24:
//!
//! - Σx has a quantum of 2^-64 ≈ 5.4e-20. Every f32 with |x| ≥ 2^-41 ≈ 4.5e-13
//!   is held exactly (its ulp, 2^(e−23), is a multiple of 2^-64); smaller ones
//!   are rounded by at most 2^-65.
//! - Σx² has a quantum of 2^-40 ≈ 9.1e-13: each square is rounded by at most
//!   4.5e-13 (exact when x² ≥ 2^7), far below what an f32 variance image shows.
//! - One sample adds at most 2^24 · 2^64 = 2^88 to Σx and 2^48 · 2^40 = 2^88 to
//!   Σx², so 2^39 ≈ 5.5·10^11 samples *of the maximum value* fit in one pixel
//!   before either i128 (< 2^127) could overflow; real pixels, with values
//!   near 1 and at most millions of samples, are ~2^60 away from it.
//! - 2^24 ≈ 1.7·10^7 is the largest accepted |x|: larger samples are rejected
//!   like NaNs (a radiance that large is a numerical accident, not light).

use super::{SQUARE_SHIFT, SUM_SHIFT, cold_path};

/// The f32 bits of the fast path of [`fixed_point`]: positive x in
/// [2^-29, 2^23) (biased exponents 98 to 149), where x · 2^64 is an integer
/// below 2^87 (one 64 × 64 → 128-bit product of m and a power of two) and
/// x² · 2^40 one more product, rounded by its low word.
const FAST_BITS: std::ops::Range<u32> = 98 << 23..150 << 23;
/// 2^i: the fast path multiplies by table entries rather than shifting
/// (one `mul` gives both words of a 128-bit shift; a shift by a known power
/// of two would be compiled back into two shifts and selects).
const POWERS_OF_TWO: [u64; 64] = {
    let mut powers = [1u64; 64];
    let mut i = 1;
    while i < 64 {
        powers[i] = powers[i - 1] << 1;
        i += 1;
    }
    powers
};

/// (round(x · 2^SUM_SHIFT), round(x² · 2^SQUARE_SHIFT)) for the f32 bits
/// `bits` of a finite |x| ≤ [`MAX_SAMPLE`], rounding half away from zero (as
/// `f64::round`), in integer arithmetic: x = ±m · 2^e from the bits
/// (m < 2^24), so x · 2^S is ±m shifted by e + S, and x² · 2^S is m²
/// (< 2^48) shifted by 2e + S. (An f64→i128 cast does the same but is a slow
/// library call.)
#[inline(always)]
pub(super) fn fixed_point(bits: u32) -> (i128, i128) {
    if !FAST_BITS.contains(&bits) {
        return if bits << 1 == 0 {
            (0, 0)
        } else {
            fixed_point_general(bits)
        };
    }
    let (biased, m) = (bits >> 23, u64::from(bits & 0x7f_ffff | 0x80_0000));
    // e = biased − 150: x · 2^64 = m · 2^(biased − 86), biased − 86 in 12..=63.
    let sum = u128::from(m) * u128::from(POWERS_OF_TWO[(biased - 86) as usize]);
    // x² · 2^40 = m² · 2^(2·biased − 260): for biased ≥ 130 the product with
    // 2^(2·biased − 260) ≤ 2^38; below, the product p = m² · 2^(64 − k) with
    // k = 260 − 2·biased in 2..=64, and round(m² / 2^k) = ⌊(p + 2^63) / 2^64⌋
    // = high word + top bit of the low word (half up).
    let product = u128::from(m * m) * u128::from(POWERS_OF_TWO[((2 * biased - 196) & 63) as usize]);
    let square = if biased >= 130 {
        // x ≥ 8 is rare in a sample: the branch, hinted, beats the select
        // (2.5 instructions per sample less, as a profile-guided build finds).
        cold_path();
        product
    } else {
        (product >> 64) + u128::from((product as u64) >> 63)
    };
    (sum as i128, square as i128)
}

/// [`fixed_point`] outside its fast path: negative values, subnormals,
/// |x| < 2^-29 (which round) and |x| ≥ 2^23.
#[cold]
#[inline(never)]
fn fixed_point_general(bits: u32) -> (i128, i128) {
    let (biased, fraction) = ((bits >> 23) & 0xff, u64::from(bits & 0x7f_ffff));
    // Subnormals have no hidden bit and the exponent of the smallest normal.
    let (m, e) = if biased == 0 {
        (fraction, -149)
    } else {
        (fraction | 0x80_0000, biased as i32 - 150)
    };
    let sum = shift_rounded(m, e + SUM_SHIFT) as i128;
    (
        if bits >> 31 == 1 { -sum } else { sum },
        shift_rounded(m * m, 2 * e + SQUARE_SHIFT) as i128,
    )
}

/// round(m · 2^s) for m < 2^48, half up; the callers' ranges keep m · 2^s ≤ 2^88.
fn shift_rounded(m: u64, s: i32) -> u128 {
    match s {
        0.. => u128::from(m) << s,
        // m · 2^s < 2^48 · 2^-49 = 1/2: rounds to 0.
        ..-48 => 0,
        _ => {
            let k = -s;
            u128::from((m + (1 << (k - 1))) >> k)
        }
    }
}

/// The f64 nearest a fixed-point value (the i128 → f64 cast rounds to nearest).
pub(super) fn real(v: i128, shift: i32) -> f64 {
    v as f64 * 2f64.powi(-shift)
}
