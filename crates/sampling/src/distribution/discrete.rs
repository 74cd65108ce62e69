//! A discrete distribution over `0..n`, sampled by binary search in its CDF.

use super::{DistributionError, validated_total};
use crate::ONE_MINUS_EPSILON;
use crate::pdf::{Discrete, Pdf};

/// Chooses index `i` with probability `p_i = w_i / Σ_j w_j`.
///
/// The CDF is kept in f64 with `P_0 = 0` and `P_n = 1` exactly, and every
/// zero weight repeats the CDF value before it exactly, so that a zero-weight
/// entry is never drawn, not even for `u` exactly on a CDF step.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteDistribution {
    /// `P_i = Σ_{j<i} w_j / Σ_j w_j` for `i = 0..=n`.
    cdf: Vec<f64>,
    /// `p_i`, rounded to f32.
    probabilities: Vec<f32>,
    /// `Σ_j w_j`.
    total: f64,
}

/// One draw from a [`DiscreteDistribution`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteSample {
    /// The chosen index.
    pub index: usize,
    /// Its probability `p_index` (always positive).
    pub probability: Pdf<Discrete>,
    /// `(u − P_index) / p_index`: uniform on `[0, 1)` given the index, free to
    /// be reused as a fresh random number.
    pub remainder: f32,
}

impl DiscreteDistribution {
    /// The distribution proportional to `weights`.
    ///
    /// Errors: no weights, a negative, NaN or infinite weight (the error names
    /// its index), or all weights zero.
    pub fn new(weights: &[f32]) -> Result<Self, DistributionError> {
        Self::from_weights(weights)
    }

    /// [`DiscreteDistribution::new`] for weights of any float type (the 2D
    /// distribution passes its f64 row sums).
    pub(super) fn from_weights<W: Copy + Into<f64>>(
        weights: &[W],
    ) -> Result<Self, DistributionError> {
        let total = validated_total(weights)?;
        if total == 0.0 {
            return Err(DistributionError::AllZero);
        }
        let probabilities: Vec<f32> = weights.iter().map(|&w| (w.into() / total) as f32).collect();
        // Running sums of the weights whose f32 probability is positive: an entry
        // whose probability underflows f32 is dropped like a zero, so every
        // entry that can be drawn reports a positive probability. Adding 0.0
        // leaves the sum bit-identical, hence equal CDF steps for zero weights.
        let mut cdf = Vec::with_capacity(weights.len() + 1);
        cdf.push(0.0);
        let mut running = 0.0;
        for (&w, &p) in weights.iter().zip(&probabilities) {
            if p > 0.0 {
                running += w.into();
            }
            cdf.push(running);
        }
        // P_i = S_i / S_n; the last step is S_n / S_n = 1 exactly.
        for c in &mut cdf {
            *c /= running;
        }
        Ok(Self {
            cdf,
            probabilities,
            total,
        })
    }

    /// Draws an index from the uniform `u ∈ [0, 1)`: the first `i` with
    /// `u < P_{i+1}`. `u` outside `[0, 1)` is clamped into it (NaN counts as 0).
    #[inline]
    pub fn sample(&self, u: f32) -> DiscreteSample {
        // Not `clamp`, which would keep a NaN.
        let u = if u >= 0.0 {
            u.min(ONE_MINUS_EPSILON)
        } else {
            0.0
        };
        // One entry (a scene with one light): the search below would find
        // index 0 with P_0 = 0, P_1 = 1, so the remainder is u itself.
        if let [p] = self.probabilities[..] {
            return DiscreteSample {
                index: 0,
                probability: Pdf::new(p),
                remainder: u,
            };
        }
        let u = f64::from(u);
        // `cdf[1..]` is sorted, so the number of steps P_{i+1} ≤ u is that first i;
        // it is below n because P_n = 1 > u.
        let index = self.cdf[1..].partition_point(|&c| c <= u);
        let (low, high) = (self.cdf[index], self.cdf[index + 1]);
        // low ≤ u < high, so the remainder lies in [0, 1) before rounding to f32.
        let remainder = (((u - low) / (high - low)) as f32).min(ONE_MINUS_EPSILON);
        DiscreteSample {
            index,
            probability: self.probability(index),
            remainder,
        }
    }

    /// The probability `p_index` of drawing `index`; zero for an index out of
    /// range.
    #[inline]
    pub fn probability(&self, index: usize) -> Pdf<Discrete> {
        Pdf::new(self.probabilities.get(index).copied().unwrap_or(0.0))
    }

    /// The number of entries `n`, zero weights included.
    pub fn len(&self) -> usize {
        self.probabilities.len()
    }

    /// Always `false`: a distribution has at least one entry.
    pub fn is_empty(&self) -> bool {
        self.probabilities.is_empty()
    }

    /// The sum of the weights, `Σ_j w_j`.
    pub fn total(&self) -> f64 {
        self.total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distribution(weights: &[f32]) -> DiscreteDistribution {
        DiscreteDistribution::new(weights).expect("valid weights")
    }

    #[test]
    fn bad_weights_are_rejected_with_their_index() {
        assert_eq!(
            DiscreteDistribution::new(&[]),
            Err(DistributionError::Empty)
        );
        assert_eq!(
            DiscreteDistribution::new(&[0.0, 0.0]),
            Err(DistributionError::AllZero)
        );
        assert_eq!(
            DiscreteDistribution::new(&[1.0, -0.5]),
            Err(DistributionError::InvalidWeight {
                index: 1,
                value: -0.5
            })
        );
        assert_eq!(
            DiscreteDistribution::new(&[1.0, 2.0, f32::INFINITY]),
            Err(DistributionError::InvalidWeight {
                index: 2,
                value: f64::INFINITY
            })
        );
        assert!(matches!(
            DiscreteDistribution::new(&[f32::NAN, 1.0]),
            Err(DistributionError::InvalidWeight { index: 0, value }) if value.is_nan()
        ));
    }

    #[test]
    fn probabilities_and_total() {
        let d = distribution(&[1.0, 0.0, 3.0]);
        assert_eq!((d.len(), d.is_empty(), d.total()), (3, false, 4.0));
        let p: Vec<f32> = (0..4).map(|i| d.probability(i).value()).collect();
        assert_eq!(p, [0.25, 0.0, 0.75, 0.0]);
    }

    #[test]
    fn inversion_is_exact_at_the_ends_and_on_steps() {
        // CDF 0, 0.25, 0.5, 0.75, 1: u on a step starts the next entry.
        let d = distribution(&[1.0; 4]);
        for (u, index) in [
            (0.0, 0),
            (0.25, 1),
            (0.5, 2),
            (0.75, 3),
            (ONE_MINUS_EPSILON, 3),
        ] {
            let s = d.sample(u);
            assert_eq!(s.index, index, "u = {u}");
            assert_eq!(s.probability.value(), 0.25);
        }
        assert_eq!(d.sample(0.25).remainder, 0.0);
        // Zero weights at the start, middle and end are never drawn.
        let z = distribution(&[0.0, 1.0, 0.0, 0.0, 1.0, 0.0]);
        for (u, index) in [(0.0, 1), (0.5, 4), (ONE_MINUS_EPSILON, 4)] {
            assert_eq!(z.sample(u).index, index, "u = {u}");
        }
        for u in [0.5f32.next_down(), 0.5f32.next_up()] {
            assert!(z.probability(z.sample(u).index).is_positive());
        }
    }

    #[test]
    fn one_entry_returns_the_uniform_as_remainder() {
        let d = distribution(&[2.5]);
        for (u, remainder) in [
            (0.0, 0.0),
            (0.3, 0.3),
            (ONE_MINUS_EPSILON, ONE_MINUS_EPSILON),
            // Clamped to the largest f32 below 1, whatever the constant says.
            (1.0, 1.0f32.next_down()),
            (f32::INFINITY, 1.0f32.next_down()),
            (-1.0, 0.0),
            (f32::NAN, 0.0),
        ] {
            let s = d.sample(u);
            assert_eq!((s.index, s.probability.value()), (0, 1.0), "u = {u}");
            assert_eq!(s.remainder, remainder, "u = {u}");
        }
    }

    #[test]
    fn out_of_range_uniforms_are_clamped() {
        let d = distribution(&[0.0, 1.0, 2.0, 0.0]);
        for (u, index) in [(-0.5, 1), (f32::NAN, 1), (1.0, 2), (7.0, 2)] {
            let s = d.sample(u);
            assert_eq!(s.index, index, "u = {u}");
            assert!((0.0..1.0).contains(&s.remainder));
        }
    }

    #[test]
    fn remainder_is_rescaled_and_stays_below_one() {
        let d = distribution(&[1.0, 3.0]);
        assert!((d.sample(0.5).remainder - 1.0 / 3.0).abs() < 1e-7);
        // P_1 = 1/25 is not an f32; for u = 0.04f32, the f32 just below it,
        // u / P_1 = 0.99999998 rounds to 1.0 in f32 unless clamped.
        let e = distribution(&[1.0, 24.0]);
        let s = e.sample(0.04);
        assert_eq!(s.index, 0);
        assert_eq!(s.remainder, 1.0f32.next_down());
    }

    #[test]
    fn underflowing_probabilities_are_never_drawn() {
        // The smallest subnormal / 3e38 underflows f32: that entry reports probability 0 and
        // must then never be drawn, not even by u = 0.
        let d = distribution(&[f32::from_bits(1), 3e38]);
        assert_eq!(d.probability(0).value(), 0.0);
        let s = d.sample(0.0);
        assert_eq!(s.index, 1);
        assert!(s.probability.is_positive());
    }
}
