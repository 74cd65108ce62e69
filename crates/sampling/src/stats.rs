//! Running statistics of Monte Carlo estimates: Welford mean and variance
//! with exact merging, confidence intervals, and log-log slope fits for
//! convergence rates.

use statrs::distribution::{ContinuousCDF, Normal, StudentsT};
use thiserror::Error;

/// Why a statistic cannot be computed from its inputs.
#[derive(Clone, Copy, Debug, PartialEq, Error)]
pub enum StatsError {
    /// A confidence level outside `(0, 1)`.
    #[error("a confidence level must lie in (0, 1), got {level}")]
    InvalidConfidence {
        /// The rejected level.
        level: f64,
    },
    /// A number of standard errors that is negative or not finite.
    #[error("a confidence interval needs a finite z ≥ 0, got {z}")]
    InvalidZ {
        /// The rejected z.
        z: f64,
    },
    /// The abscissae and ordinates of a fit differ in number.
    #[error("{xs} abscissae but {ys} ordinates")]
    LengthMismatch {
        /// Number of abscissae.
        xs: usize,
        /// Number of ordinates.
        ys: usize,
    },
    /// A fit needs at least two points.
    #[error("a fit needs at least two points, got {len}")]
    TooFewPoints {
        /// Number of points given.
        len: usize,
    },
    /// A log-log fit met a point with a coordinate that is not positive and
    /// finite.
    #[error("point {index} = ({x}, {y}) has no finite logarithm")]
    NotPositive {
        /// Position of the point.
        index: usize,
        /// Its abscissa.
        x: f64,
        /// Its ordinate.
        y: f64,
    },
    /// All abscissae are equal, so no slope is defined.
    #[error("all abscissae are equal")]
    DegenerateAbscissae,
}

/// Count, mean and sum of squared deviations of a stream of values, updated
/// one value at a time (Welford 1962) and merged exactly (Chan, Golub &
/// LeVeque 1979), all in f64.
///
/// Fewer than two values carry no information about the spread: the mean of
/// no values is 0 and the variance of fewer than two is 0 (as pbrt-v4's
/// `VarianceEstimator`), so a confidence interval then has zero width and
/// fails any comparison rather than passing it. A NaN or infinite value
/// deliberately poisons every estimate: it is a bug upstream, not noise.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunningStats {
    count: u64,
    mean: f64,
    /// `M₂ = Σ (x − x̄)²`.
    m2: f64,
}

/// A two-sided interval `[low, high]` around an estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfidenceInterval {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl ConfidenceInterval {
    /// Whether `x` lies in `[low, high]`.
    pub fn contains(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

impl RunningStats {
    /// No values yet.
    pub const fn new() -> Self {
        Self {
            count: 0,
            mean: 0.0,
            m2: 0.0,
        }
    }

    /// Adds one value (Welford 1962): `δ = x − x̄`, `x̄ += δ / n`,
    /// `M₂ += δ (x − x̄_new)`.
    pub fn push(&mut self, x: f64) {
        self.count += 1;
        let delta = x - self.mean;
        self.mean += delta / self.count as f64;
        self.m2 += delta * (x - self.mean);
    }

    /// Adds all values of `other`, exactly as if they had been pushed here
    /// (Chan, Golub & LeVeque 1979, eq. 2.1): with `δ = x̄_b − x̄_a`,
    /// `x̄ = x̄_a + δ n_b / n` and `M₂ = M₂a + M₂b + δ² n_a n_b / n`.
    pub fn merge(&mut self, other: &Self) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *other;
            return;
        }
        let (na, nb) = (self.count as f64, other.count as f64);
        let n = na + nb;
        let delta = other.mean - self.mean;
        self.mean += delta * nb / n;
        self.m2 += other.m2 + delta * delta * na * nb / n;
        self.count += other.count;
    }

    /// The number of values `n`.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The mean `x̄` (0 for no values).
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// The unbiased sample variance `s² = M₂ / (n − 1)` (0 for `n < 2`).
    pub fn variance(&self) -> f64 {
        if self.count < 2 {
            0.0
        } else {
            self.m2 / (self.count - 1) as f64
        }
    }

    /// The estimated variance of the mean, `s² / n`.
    pub fn variance_of_mean(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.variance() / self.count as f64
        }
    }

    /// The standard error of the mean, `s / √n`.
    pub fn standard_error(&self) -> f64 {
        self.variance_of_mean().sqrt()
    }

    /// `x̄ ± z · s/√n`, e.g. `z = 4` for the "within four standard errors"
    /// tests, or `z` from [`z_for_confidence`].
    pub fn confidence_interval(&self, z: f64) -> Result<ConfidenceInterval, StatsError> {
        if !(z >= 0.0 && z.is_finite()) {
            return Err(StatsError::InvalidZ { z });
        }
        let half_width = z * self.standard_error();
        Ok(ConfidenceInterval {
            low: self.mean - half_width,
            high: self.mean + half_width,
        })
    }
}

impl Extend<f64> for RunningStats {
    fn extend<I: IntoIterator<Item = f64>>(&mut self, values: I) {
        values.into_iter().for_each(|x| self.push(x));
    }
}

impl FromIterator<f64> for RunningStats {
    fn from_iter<I: IntoIterator<Item = f64>>(values: I) -> Self {
        let mut stats = Self::new();
        stats.extend(values);
        stats
    }
}

/// The `z` of a two-sided normal confidence interval at `level`:
/// `z = Φ⁻¹((1 + level) / 2)`, e.g. 1.96 for 0.95.
pub fn z_for_confidence(level: f64) -> Result<f64, StatsError> {
    if !(level > 0.0 && level < 1.0) {
        return Err(StatsError::InvalidConfidence { level });
    }
    Ok(Normal::standard().inverse_cdf(0.5 * (1.0 + level)))
}

/// The `t` of a two-sided Student-t confidence interval at `level` with
/// `dof` degrees of freedom (the interval of a mean of `dof + 1` values,
/// `x̄ ± t s/√n`), e.g. 4.303 for 0.95 and 2 degrees of freedom.
pub fn t_for_confidence(level: f64, dof: u64) -> Result<f64, StatsError> {
    if !(level > 0.0 && level < 1.0) {
        return Err(StatsError::InvalidConfidence { level });
    }
    if dof == 0 {
        return Err(StatsError::TooFewPoints { len: 1 });
    }
    let t =
        StudentsT::new(0.0, 1.0, dof as f64).map_err(|_| StatsError::TooFewPoints { len: 1 })?;
    Ok(t.inverse_cdf(0.5 * (1.0 + level)))
}

/// The least-squares slope `b` of `ln y = a + b ln x`:
/// `b = Σ (X − X̄)(Y − Ȳ) / Σ (X − X̄)²` with `X = ln x`, `Y = ln y`. For a
/// convergence test, `xs` are sample counts and `ys` errors; `b ≈ −1/2` is
/// the Monte Carlo rate.
pub fn log_log_slope(xs: &[f64], ys: &[f64]) -> Result<f64, StatsError> {
    if xs.len() != ys.len() {
        return Err(StatsError::LengthMismatch {
            xs: xs.len(),
            ys: ys.len(),
        });
    }
    if xs.len() < 2 {
        return Err(StatsError::TooFewPoints { len: xs.len() });
    }
    let logs = xs
        .iter()
        .zip(ys)
        .enumerate()
        .map(|(index, (&x, &y))| {
            let usable = |v: f64| v > 0.0 && v.is_finite();
            if usable(x) && usable(y) {
                Ok((x.ln(), y.ln()))
            } else {
                Err(StatsError::NotPositive { index, x, y })
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let n = logs.len() as f64;
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let (sxy, sxx) = logs.iter().fold((0.0, 0.0), |(sxy, sxx), &(x, y)| {
        let dx = x - mean_x;
        (sxy + dx * (y - mean_y), sxx + dx * dx)
    });
    if sxx == 0.0 {
        return Err(StatsError::DegenerateAbscissae);
    }
    Ok(sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SampleStream;

    fn relative_error(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// `n` uniforms in `[0, 1)` from stream `pixel` of seed 9.
    fn uniforms(pixel: u32, n: u32) -> Vec<f64> {
        (0..n)
            .map(|i| SampleStream::new(9, pixel, i).next_f64())
            .collect()
    }

    #[test]
    fn known_data_set() {
        let s: RunningStats = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]
            .into_iter()
            .collect();
        assert_eq!((s.count(), s.mean()), (8, 5.0));
        assert!(relative_error(s.variance(), 32.0 / 7.0) < 1e-15);
        assert!(relative_error(s.variance_of_mean(), 4.0 / 7.0) < 1e-15);
        assert!(relative_error(s.standard_error(), (4.0f64 / 7.0).sqrt()) < 1e-15);
        let ci = s.confidence_interval(2.0).expect("z ≥ 0");
        assert!(relative_error(ci.high - ci.low, 4.0 * (4.0f64 / 7.0).sqrt()) < 1e-15);
        assert!(ci.contains(5.0) && !ci.contains(7.0));
    }

    #[test]
    fn too_few_values_have_no_spread() {
        let mut s = RunningStats::new();
        assert_eq!(
            (s.count(), s.mean(), s.variance(), s.standard_error()),
            (0, 0.0, 0.0, 0.0)
        );
        s.push(3.0);
        assert_eq!(
            (s.count(), s.mean(), s.variance(), s.standard_error()),
            (1, 3.0, 0.0, 0.0)
        );
    }

    #[test]
    fn large_offset_is_stable() {
        // NIST StRD NumAcc4: 1e9 + 0.2, then 1e9 + 0.1 and 1e9 + 0.3 alternating
        // 500 times each; certified mean 1000000000.2, standard deviation 0.1.
        // Σx² − n x̄² would lose every digit (x² ≈ 1e18, ulp 128).
        let mut values = vec![1_000_000_000.2];
        for _ in 0..500 {
            values.extend([1_000_000_000.1, 1_000_000_000.3]);
        }
        let s: RunningStats = values.iter().copied().collect();
        assert!(relative_error(s.mean(), 1_000_000_000.2) < 1e-15);
        // The stored inputs are 1e9 ± 0.1 rounded to the ulp 1.2e-7 of 1e9, so
        // their exact variance, in rational arithmetic, is 0.00999999284744391;
        // Welford reaches it to 4e-9.
        assert!(
            relative_error(s.variance(), 0.00999999284744391) < 1e-8,
            "s² = {}",
            s.variance()
        );
    }

    #[test]
    fn merge_equals_accumulating_everything() {
        let values = uniforms(1, 3000);
        let all: RunningStats = values.iter().map(|x| 10.0 * x - 3.0).collect();
        let parts: Vec<RunningStats> = [0..1, 1..700, 700..2999, 2999..3000]
            .into_iter()
            .map(|r| values[r].iter().map(|x| 10.0 * x - 3.0).collect())
            .collect();
        let close = |a: &RunningStats, b: &RunningStats| {
            a.count() == b.count()
                && relative_error(a.mean(), b.mean()) < 1e-12
                && relative_error(a.variance(), b.variance()) < 1e-12
        };
        // Left to right.
        let mut left = RunningStats::new();
        parts.iter().for_each(|p| left.merge(p));
        assert!(close(&left, &all), "{left:?} vs {all:?}");
        // Right to left: (a + (b + (c + d))).
        let right = parts.iter().rev().fold(RunningStats::new(), |acc, p| {
            let mut p = *p;
            p.merge(&acc);
            p
        });
        assert!(close(&right, &all), "{right:?} vs {all:?}");
        // The empty accumulator is the identity on both sides.
        let mut e = all;
        e.merge(&RunningStats::new());
        assert_eq!(e, all);
    }

    #[test]
    fn standard_error_of_uniform_mean() {
        // SE of the mean of U[0,1) is 1/√(12 N); the estimate's own relative
        // error is √((κ − 1)/(4N)) ≈ 1.4e-3 for κ = 9/5, N = 1e5: allow 1 %.
        let n = 100_000;
        let s: RunningStats = uniforms(2, n).into_iter().collect();
        let se = (12.0 * n as f64).sqrt().recip();
        assert!(
            relative_error(s.standard_error(), se) < 0.01,
            "{}",
            s.standard_error()
        );
        assert!(s.confidence_interval(4.0).expect("z ≥ 0").contains(0.5));
    }

    #[test]
    fn confidence_levels() {
        assert!((z_for_confidence(0.95).expect("level in (0, 1)") - 1.959_963_985).abs() < 1e-8);
        assert!((z_for_confidence(0.6827).expect("level in (0, 1)") - 1.0).abs() < 1e-3);
        for level in [0.0, 1.0, -0.5, f64::NAN] {
            assert!(z_for_confidence(level).is_err(), "level {level}");
            assert!(t_for_confidence(level, 3).is_err(), "level {level}");
        }
        // Student's table: t(0.975; 2) = 4.303, t(0.975; 9) = 2.262.
        assert!((t_for_confidence(0.95, 2).expect("valid") - 4.302_653).abs() < 1e-5);
        assert!((t_for_confidence(0.95, 9).expect("valid") - 2.262_157).abs() < 1e-5);
        assert!(t_for_confidence(0.95, 0).is_err());
        for z in [-1.0, f64::INFINITY, f64::NAN] {
            assert!(
                RunningStats::new().confidence_interval(z).is_err(),
                "z = {z}"
            );
        }
    }

    #[test]
    fn slope_fit_is_exact_on_power_laws() {
        let xs: Vec<f64> = (0..8).map(|k| 100.0 * 2f64.powi(k)).collect();
        for exponent in [-0.5, -1.0, 2.0, 0.0] {
            let ys: Vec<f64> = xs.iter().map(|x| 3.0 * x.powf(exponent)).collect();
            let slope = log_log_slope(&xs, &ys).expect("valid points");
            assert!((slope - exponent).abs() < 1e-12, "{slope} vs {exponent}");
        }
    }

    #[test]
    fn slope_fit_rejects_bad_points() {
        assert_eq!(
            log_log_slope(&[1.0, 2.0], &[1.0]),
            Err(StatsError::LengthMismatch { xs: 2, ys: 1 })
        );
        assert_eq!(
            log_log_slope(&[1.0], &[1.0]),
            Err(StatsError::TooFewPoints { len: 1 })
        );
        assert_eq!(
            log_log_slope(&[1.0, 2.0], &[1.0, 0.0]),
            Err(StatsError::NotPositive {
                index: 1,
                x: 2.0,
                y: 0.0
            })
        );
        assert_eq!(
            log_log_slope(&[2.0, 2.0], &[1.0, 3.0]),
            Err(StatsError::DegenerateAbscissae)
        );
    }
}
