//! Reproducible random streams: a sample's numbers are a pure function of
//! `(seed, pixel, sample index, dimension)`.
//!
//! # The scheme
//!
//! A [`SampleStream`] is a counter-based generator. For the key
//! `(seed, pixel, index)` it computes once
//!
//! ```text
//! base = mix(seed · K₁ ⊕ mix(pixel << 32 | index))
//! ```
//!
//! and the value of dimension `d` is `mix(base + (d + 1) · γ)`, where `mix` is
//! the SplitMix64 finaliser (Steele, Lea, Flood 2014; Stafford's variant 13)
//! and `γ` the 64-bit golden ratio. Each call to [`SampleStream::next_f32`]
//! consumes the next dimension. Nothing depends on which thread renders which
//! pixel, or in which order: a render is bit-for-bit the same on any number of
//! threads, and renders of disjoint sample-index ranges of the same seed merge
//! into exactly the render of their union.
//!
//! Floats take the top 24 bits (f32) or 53 bits (f64) of the hash, so values
//! lie in `[0, 1)` and never reach 1.

use glam::Vec2;

const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;
const SEED_MULTIPLIER: u64 = 0xD1B5_4A32_D192_ED03;

/// SplitMix64's finaliser: a bijective avalanche mix of 64 bits.
#[inline]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random numbers of one sample of one pixel, dimension after dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleStream {
    base: u64,
    dimension: u32,
}

impl SampleStream {
    /// The stream of sample `index` of pixel `pixel` (a linear pixel index, or
    /// any other 32-bit identifier of the estimator) under `seed`.
    #[inline]
    pub fn new(seed: u64, pixel: u32, index: u32) -> Self {
        let key = mix64(((pixel as u64) << 32) | index as u64);
        Self {
            base: mix64(seed.wrapping_mul(SEED_MULTIPLIER) ^ key),
            dimension: 0,
        }
    }

    /// A stream none of whose numbers will be drawn, only its dimension
    /// counter used (the Sobol sampler's): it skips the key's two hashes.
    #[inline]
    pub(crate) const fn counter_only() -> Self {
        Self {
            base: 0,
            dimension: 0,
        }
    }

    /// The dimension the next call will return.
    #[inline]
    pub fn dimension(&self) -> u32 {
        self.dimension
    }

    /// Jump to dimension `dimension` (e.g. to give each bounce a fixed block).
    #[inline]
    pub fn set_dimension(&mut self, dimension: u32) {
        self.dimension = dimension;
    }

    /// The 64 random bits of dimension `dimension`, without advancing.
    #[inline]
    pub fn bits_at(&self, dimension: u32) -> u64 {
        mix64(
            self.base
                .wrapping_add((dimension as u64 + 1).wrapping_mul(GOLDEN_GAMMA)),
        )
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let bits = self.bits_at(self.dimension);
        self.dimension = self.dimension.wrapping_add(1);
        bits
    }

    /// The next uniform number in `[0, 1)`, with 24 random bits.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// The next uniform number in `[0, 1)`, with 53 random bits.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The next point of `[0, 1)²` (two dimensions).
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let x = self.next_f32();
        Vec2::new(x, self.next_f32())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_depend_only_on_the_key() {
        let mut a = SampleStream::new(7, 123, 4);
        let mut b = SampleStream::new(7, 123, 4);
        let xs: Vec<f32> = (0..16).map(|_| a.next_f32()).collect();
        let ys: Vec<f32> = (0..16).map(|_| b.next_f32()).collect();
        assert_eq!(xs, ys);
        let mut c = SampleStream::new(7, 123, 4);
        c.set_dimension(5);
        assert_eq!(c.next_f32(), xs[5]);
        // Any change of key changes the numbers.
        for (s, p, i) in [(8, 123, 4), (7, 124, 4), (7, 123, 5)] {
            assert_ne!(SampleStream::new(s, p, i).next_f32(), xs[0]);
        }
    }

    #[test]
    fn floats_are_in_the_unit_interval_with_the_right_mean() {
        let n = 1 << 16;
        let mut sum = 0.0f64;
        for i in 0..n {
            let mut s = SampleStream::new(1, i, 0);
            let x = s.next_f32();
            let y = s.next_f64();
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            sum += x as f64;
        }
        // Mean of U[0,1) has standard error 1/√(12 n) ≈ 1.1e-3; allow 5σ.
        assert!((sum / n as f64 - 0.5).abs() < 5.0 * (1.0 / (12.0 * n as f64)).sqrt());
    }

    #[test]
    fn neighbouring_keys_are_uncorrelated() {
        // Pearson correlation of dimension 0 between adjacent pixels and
        // between adjacent dimensions; |r| < 4/√n for independent streams.
        let n = 1 << 15;
        let pairs = |f: &dyn Fn(u32) -> (f64, f64)| {
            let (mut sx, mut sy, mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                let (x, y) = f(i);
                sx += x;
                sy += y;
                sxy += x * y;
                sxx += x * x;
                syy += y * y;
            }
            let nf = n as f64;
            let cov = sxy / nf - sx * sy / nf / nf;
            cov / ((sxx / nf - (sx / nf).powi(2)) * (syy / nf - (sy / nf).powi(2))).sqrt()
        };
        let r_pixels = pairs(&|i| {
            (
                SampleStream::new(3, i, 0).next_f64(),
                SampleStream::new(3, i + 1, 0).next_f64(),
            )
        });
        let r_dims = pairs(&|i| {
            let mut s = SampleStream::new(3, 0, i);
            (s.next_f64(), s.next_f64())
        });
        let bound = 4.0 / (n as f64).sqrt();
        assert!(r_pixels.abs() < bound, "pixel correlation {r_pixels}");
        assert!(r_dims.abs() < bound, "dimension correlation {r_dims}");
    }
}
