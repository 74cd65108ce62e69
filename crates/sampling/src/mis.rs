//! Multiple-importance-sampling weights: the balance and power heuristics of
//! Veach & Guibas 1995 for any number of techniques, and the MIS estimator's
//! per-sample contribution.
//!
//! # The two models (Veach 1997, thesis §9.2)
//!
//! Techniques `i = 1..k` with densities `p_i` (all of one measure) estimate
//! `I = ∫ f dμ`.
//!
//! - Multi-sample model: technique `i` draws `n_i` samples `X_ij` and
//!   `F = Σ_i Σ_j w_i(X_ij) f(X_ij) / (n_i p_i(X_ij))`.
//! - One-sample model: one technique `I` is chosen with probability `c_I`,
//!   draws one `X`, and `F = w_I(X) f(X) / (c_I p_I(X))`.
//!
//! Both are unbiased whenever `Σ_i w_i(x) = 1` wherever `f(x) ≠ 0`, and both
//! use the same weights with `n_i` replaced by `c_i` in the one-sample model.
//! So a [`Technique`] carries a `count` that is `n_i` or `c_i`, and
//! [`Heuristic::contribution`] is the term `w_i f / (count_i p_i)` of either.
//!
//! The power heuristic (thesis §9.2.3) is
//! `w_i = (n_i p_i)^β / Σ_j (n_j p_j)^β`; `β = 1` is the balance heuristic
//! (§9.2.2), `β = 2` Veach's recommendation.
//!
//! Every pdf in one weight must have the same measure; mixing an area pdf
//! with a solid-angle pdf does not compile:
//!
//! ```compile_fail
//! use sampling::mis::power_heuristic2;
//! use sampling::pdf::{Area, Pdf, SolidAngle};
//! let _ = power_heuristic2(1.0, Pdf::<Area>::new(1.0), 1.0, Pdf::<SolidAngle>::new(2.0));
//! ```

use std::fmt;

use thiserror::Error;

use crate::pdf::Pdf;

/// Why a heuristic cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum MisError {
    /// The power heuristic's exponent must be positive (`∞` is allowed: the
    /// maximum heuristic).
    #[error("the power heuristic needs an exponent β > 0, got {beta}")]
    InvalidExponent {
        /// The rejected exponent.
        beta: f32,
    },
}

/// One sampling technique as MIS sees it at a sample point `x`.
pub struct Technique<M> {
    /// `n_i`, the number of samples it takes (multi-sample model), or `c_i`,
    /// the probability of choosing it (one-sample model).
    pub count: f32,
    /// Its density `p_i(x)`; `∞` for a delta technique that produced `x`.
    pub pdf: Pdf<M>,
}

impl<M> Technique<M> {
    /// The technique used `count` times (or chosen with probability `count`)
    /// with density `pdf` at the point.
    pub const fn new(count: f32, pdf: Pdf<M>) -> Self {
        Self { count, pdf }
    }

    /// `n_i p_i` in f64 (no overflow for finite f32 inputs); a negative or
    /// NaN product counts as zero, a technique that cannot produce `x`.
    fn effective_density(&self) -> f64 {
        let q = f64::from(self.count) * f64::from(self.pdf.value());
        if q > 0.0 { q } else { 0.0 }
    }
}

// Manual impls: derives would demand bounds on the measure marker.
impl<M> Clone for Technique<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for Technique<M> {}
impl<M: Default + fmt::Debug> fmt::Debug for Technique<M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Technique")
            .field("count", &self.count)
            .field("pdf", &self.pdf)
            .finish()
    }
}

/// A power heuristic `w_i = (n_i p_i)^β / Σ_j (n_j p_j)^β` with `β > 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heuristic {
    beta: f32,
}

impl Heuristic {
    /// The balance heuristic, `β = 1` (Veach 1997, §9.2.2).
    pub const BALANCE: Self = Self { beta: 1.0 };
    /// The power heuristic with Veach's `β = 2` (§9.2.3).
    pub const POWER: Self = Self { beta: 2.0 };

    /// The power heuristic with exponent `beta > 0`; `beta = ∞` gives the
    /// maximum heuristic (weight 1 for the largest `n_i p_i`).
    pub fn power(beta: f32) -> Result<Self, MisError> {
        if beta > 0.0 {
            Ok(Self { beta })
        } else {
            Err(MisError::InvalidExponent { beta })
        }
    }

    /// The exponent `β`.
    pub fn beta(self) -> f32 {
        self.beta
    }

    /// The weight `w_i` of technique `this` against `others` (all the other
    /// techniques, not `this`), in `[0, 1]` and never NaN:
    ///
    /// - computed as `(q_i/q_max)^β / Σ_j (q_j/q_max)^β` with `q = n p`, so
    ///   large finite pdfs cannot overflow;
    /// - if some `q` is infinite (delta techniques), those techniques share
    ///   the weight equally (1 for a single one) and all others get 0;
    /// - if every `q` is zero, no technique could have produced the point and
    ///   the weight is 0.
    // Inline: with a constant heuristic and a fixed number of other
    // techniques (as in `power_heuristic2`) the loops and the β test fold away.
    #[inline]
    pub fn weight<M>(self, this: Technique<M>, others: &[Technique<M>]) -> f32 {
        let q_this = this.effective_density();
        let q_others = || others.iter().map(Technique::effective_density);
        // No q is NaN (`effective_density`), so a plain compare is the max.
        let q_max = q_others().fold(q_this, |max, q| if q > max { q } else { max });
        if q_max == 0.0 {
            return 0.0;
        }
        if q_max == f64::INFINITY {
            if q_this < f64::INFINITY {
                return 0.0;
            }
            let deltas = 1 + q_others().filter(|&q| q == f64::INFINITY).count();
            return 1.0 / deltas as f32;
        }
        // The largest term is 1, so the denominator is at least 1.
        let term = |q: f64| self.power_of(q / q_max);
        let t_this = term(q_this);
        (t_this / (t_this + q_others().map(term).sum::<f64>())) as f32
    }

    /// `w_i f / (n_i p_i)`: what one sample `x` of technique `this` with
    /// integrand value `f = f(x)` adds to the MIS estimator, in the
    /// multi-sample model (`count = n_i`, sum over all samples of all
    /// techniques) and in the one-sample model (`count = c_i`, one term).
    /// Zero where `n_i p_i` is zero or infinite: a delta technique's `f / p`
    /// is a ratio of deltas the caller evaluates itself.
    pub fn contribution<M>(self, f: f32, this: Technique<M>, others: &[Technique<M>]) -> f32 {
        let q = this.effective_density();
        if q == 0.0 || q == f64::INFINITY {
            return 0.0;
        }
        (f64::from(self.weight(this, others)) * f64::from(f) / q) as f32
    }

    /// `r^β`, with the two common exponents exact and fast.
    fn power_of(self, r: f64) -> f64 {
        if self.beta == 1.0 {
            r
        } else if self.beta == 2.0 {
            r * r
        } else {
            r.powf(f64::from(self.beta))
        }
    }
}

/// The balance heuristic weight `n_i p_i / Σ_j n_j p_j` of `this` against
/// `others` (see [`Heuristic::weight`]).
pub fn balance_heuristic<M>(this: Technique<M>, others: &[Technique<M>]) -> f32 {
    Heuristic::BALANCE.weight(this, others)
}

/// The power heuristic weight (`β = 2`) of `this` against `others` (see
/// [`Heuristic::weight`]).
pub fn power_heuristic<M>(this: Technique<M>, others: &[Technique<M>]) -> f32 {
    Heuristic::POWER.weight(this, others)
}

/// The two-technique power heuristic (`β = 2`): the weight of technique `f`
/// with `n_f` samples and density `pdf_f` against `g`,
/// `(n_f p_f)² / ((n_f p_f)² + (n_g p_g)²)` (Veach 1997, §9.2.3).
// Inline: with constant counts the products fold away too (callers that
// want one out-of-line copy wrap it, as the path tracer does).
#[inline]
pub fn power_heuristic2<M>(n_f: f32, pdf_f: Pdf<M>, n_g: f32, pdf_g: Pdf<M>) -> f32 {
    power_heuristic(Technique::new(n_f, pdf_f), &[Technique::new(n_g, pdf_g)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pdf::SolidAngle;
    use crate::rng::SampleStream;
    use crate::stats::RunningStats;

    type T = Technique<SolidAngle>;

    fn t(count: f32, pdf: f32) -> T {
        Technique::new(count, Pdf::new(pdf))
    }

    /// The weight of technique `i` of `all` against the rest.
    fn weight_of(h: Heuristic, all: &[T], i: usize) -> f32 {
        let others: Vec<T> = all
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &t)| t)
            .collect();
        h.weight(all[i], &others)
    }

    #[test]
    fn known_values() {
        assert_eq!(balance_heuristic(t(1.0, 1.0), &[t(1.0, 3.0)]), 0.25);
        assert_eq!(power_heuristic(t(1.0, 1.0), &[t(1.0, 3.0)]), 0.1);
        assert!((balance_heuristic(t(2.0, 1.0), &[t(1.0, 1.0)]) - 2.0 / 3.0).abs() < 1e-7);
        assert_eq!(
            power_heuristic2(2.0, Pdf::<SolidAngle>::new(1.0), 1.0, Pdf::new(1.0)),
            0.8
        );
        let cubic = Heuristic::power(3.0).expect("β > 0");
        assert!((cubic.weight(t(1.0, 2.0), &[t(1.0, 1.0), t(1.0, 1.0)]) - 0.8).abs() < 1e-7);
        let max = Heuristic::power(f32::INFINITY).expect("β > 0");
        assert_eq!(max.weight(t(1.0, 2.0), &[t(1.0, 1.0)]), 1.0);
        assert_eq!(max.weight(t(1.0, 1.0), &[t(1.0, 2.0)]), 0.0);
        // A technique on its own takes all the weight.
        assert_eq!(power_heuristic(t(1.0, 0.3), &[]), 1.0);
    }

    #[test]
    fn the_exponent_is_the_one_given() {
        assert_eq!(Heuristic::BALANCE.beta(), 1.0);
        assert_eq!(Heuristic::POWER.beta(), 2.0);
        for beta in [0.5, 3.5, f32::INFINITY] {
            assert_eq!(Heuristic::power(beta).map(Heuristic::beta), Ok(beta));
        }
    }

    #[test]
    fn techniques_print_their_count_and_density() {
        assert_eq!(
            format!("{:?}", t(2.0, 0.5)),
            "Technique { count: 2.0, pdf: Pdf<SolidAngle>(0.5) }"
        );
    }

    #[test]
    fn invalid_exponents_are_rejected() {
        for beta in [0.0, -1.0, f32::NAN] {
            assert!(Heuristic::power(beta).is_err(), "β = {beta}");
        }
        assert_eq!(Heuristic::power(2.0), Ok(Heuristic::POWER));
    }

    #[test]
    fn deltas_zeros_and_huge_pdfs_give_no_nan() {
        let inf = f32::INFINITY;
        assert_eq!(power_heuristic(t(1.0, inf), &[t(1.0, 5.0)]), 1.0);
        assert_eq!(power_heuristic(t(1.0, 5.0), &[t(1.0, inf)]), 0.0);
        assert_eq!(
            balance_heuristic(t(1.0, inf), &[t(1.0, inf), t(1.0, 1.0)]),
            0.5
        );
        assert_eq!(power_heuristic(t(1.0, 0.0), &[t(1.0, 0.0)]), 0.0);
        assert_eq!(power_heuristic(t(1.0, 0.0), &[t(1.0, 2.0)]), 0.0);
        assert_eq!(power_heuristic(t(1.0, f32::NAN), &[t(1.0, 2.0)]), 0.0);
        assert_eq!(power_heuristic(t(1.0, -1.0), &[t(0.0, inf)]), 0.0);
        // (1e30)² overflows f32 but not the weight.
        assert_eq!(power_heuristic(t(1.0, 1e30), &[t(1.0, 1e30)]), 0.5);
        assert_eq!(power_heuristic(t(1.0, 1e-30), &[t(1.0, 1e-30)]), 0.5);
        assert_eq!(Heuristic::POWER.contribution(1.0, t(1.0, inf), &[]), 0.0);
        assert_eq!(
            Heuristic::POWER.contribution(1.0, t(1.0, 0.0), &[t(1.0, 1.0)]),
            0.0
        );
    }

    #[test]
    fn weights_sum_to_one_and_balance_is_power_one() {
        let heuristics = [
            Heuristic::BALANCE,
            Heuristic::POWER,
            Heuristic::power(0.5).expect("β > 0"),
            Heuristic::power(3.5).expect("β > 0"),
            Heuristic::power(f32::INFINITY).expect("β > 0"),
        ];
        let power_one = Heuristic::power(1.0).expect("β > 0");
        for trial in 0..500 {
            let mut s = SampleStream::new(11, 0, trial);
            let k = 1 + (s.next_f32() * 5.0) as usize;
            let all: Vec<T> = (0..k)
                .map(|_| {
                    // One pdf in four is zero; the others span six decades.
                    let zero = s.next_f32() < 0.25;
                    let pdf = if zero {
                        0.0
                    } else {
                        10f32.powf(6.0 * s.next_f32() - 3.0)
                    };
                    t((1.0 + 8.0 * s.next_f32()).floor(), pdf)
                })
                .collect();
            let any_positive = all.iter().any(|t| t.pdf.value() > 0.0);
            for h in heuristics {
                let sum: f32 = (0..k).map(|i| weight_of(h, &all, i)).sum();
                let expected = if any_positive { 1.0 } else { 0.0 };
                assert!((sum - expected).abs() < 1e-6, "{h:?}, {all:?}: Σw = {sum}");
            }
            for i in 0..k {
                let (b, p) = (
                    weight_of(Heuristic::BALANCE, &all, i),
                    weight_of(power_one, &all, i),
                );
                assert!((b - p).abs() <= 1e-7, "{all:?}");
            }
        }
    }

    /// `f(x) = x² + 1/2` on `[0, 1)`, `I = 5/6`, with technique 0 uniform
    /// (`p = 1`) and technique 1 linear (`p = 2x`, `x = √u`).
    fn integrand(x: f32) -> f32 {
        x * x + 0.5
    }
    const INTEGRAL: f64 = 5.0 / 6.0;

    fn draw(technique: usize, u: f32) -> f32 {
        if technique == 0 { u } else { u.sqrt() }
    }

    /// The techniques at `x` with counts `counts`.
    fn techniques(x: f32, counts: [f32; 2]) -> [T; 2] {
        [t(counts[0], 1.0), t(counts[1], 2.0 * x)]
    }

    /// `|mean − I| < 4 SE` over the estimates, which must be finite, and
    /// precise enough to see a 0.5 % bias with probability 0.9.
    fn assert_unbiased(label: &str, estimates: impl Iterator<Item = f64>) {
        let stats: RunningStats = estimates.collect();
        let error = (stats.mean() - INTEGRAL).abs();
        let se = stats.standard_error();
        assert!(
            se > 0.0 && error < 4.0 * se,
            "{label}: {} ± {se} vs {INTEGRAL}",
            stats.mean()
        );
        let bound = crate::warp::triangle::tests::MAX_RELATIVE_SE * INTEGRAL;
        assert!(se <= bound, "{label}: SE {se} cannot see a 0.5 % bias");
    }

    #[test]
    fn multi_sample_estimator_is_unbiased() {
        // One uniform and two linear samples per estimate (Veach 1997, §9.2.1).
        let counts = [1.0, 2.0];
        for h in [Heuristic::BALANCE, Heuristic::POWER] {
            let estimates = (0..200_000).map(|trial| {
                let mut s = SampleStream::new(5, 1, trial);
                let mut estimate = 0.0f64;
                for (technique, &n) in counts.iter().enumerate() {
                    for _ in 0..n as usize {
                        let x = draw(technique, s.next_f32());
                        let [a, b] = techniques(x, counts);
                        let (this, other) = if technique == 0 { (a, b) } else { (b, a) };
                        estimate += f64::from(h.contribution(integrand(x), this, &[other]));
                    }
                }
                estimate
            });
            assert_unbiased(&format!("multi-sample {h:?}"), estimates);
        }
    }

    #[test]
    fn one_sample_estimator_is_unbiased() {
        // Technique 0 chosen with probability 0.3, technique 1 with 0.7 (§9.2.4).
        let choice = [0.3, 0.7];
        for h in [Heuristic::BALANCE, Heuristic::POWER] {
            let estimates = (0..200_000).map(|trial| {
                let mut s = SampleStream::new(6, 1, trial);
                let technique = usize::from(s.next_f32() >= choice[0]);
                let x = draw(technique, s.next_f32());
                let [a, b] = techniques(x, choice);
                let (this, other) = if technique == 0 { (a, b) } else { (b, a) };
                f64::from(h.contribution(integrand(x), this, &[other]))
            });
            assert_unbiased(&format!("one-sample {h:?}"), estimates);
        }
    }
}
