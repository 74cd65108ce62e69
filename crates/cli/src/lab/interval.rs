//! A figure over several independent runs (`--seeds K`): the mean and its
//! 95 % confidence interval, `x̄ ± t(0.975, K − 1) s/√K` (Student's t: K is
//! small), or the one value of a single run, said to be one.

use sampling::stats::{RunningStats, t_for_confidence};

pub use crate::significant;

/// The confidence level of every interval the lab reports.
pub const LEVEL: f64 = 0.95;

/// A mean over runs and the half-width of its 95 % interval (`None` for one run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// The mean over the runs.
    pub mean: f64,
    /// Half the width of the 95 % confidence interval of the mean; `None`
    /// with a single run (no spread to measure).
    pub half_width: Option<f64>,
}

impl Interval {
    /// The mean and interval of `values`, one per run.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let stats: RunningStats = values.into_iter().collect();
        let half_width = (stats.count() >= 2).then(|| {
            let t = t_for_confidence(LEVEL, stats.count() - 1).expect("a valid level and dof");
            t * stats.standard_error()
        });
        Self {
            mean: stats.mean(),
            half_width,
        }
    }

    /// `1.23e-3 ± 4.56e-5`, or the value alone for one run, in 3 significant digits.
    pub fn text(&self) -> String {
        match self.half_width {
            Some(h) => format!("{} ± {}", significant(self.mean), significant(h)),
            None => significant(self.mean),
        }
    }

    /// The interval's ends (the value itself, twice, for one run).
    pub fn bounds(&self) -> (f64, f64) {
        let h = self.half_width.unwrap_or(0.0);
        (self.mean - h, self.mean + h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_and_digits() {
        let one = Interval::of([2.0]);
        assert_eq!((one.mean, one.half_width), (2.0, None));
        assert_eq!(one.text(), "2.00");
        // 1, 2, 3: mean 2, s = 1, t(0.975; 2) = 4.303.
        let three = Interval::of([1.0, 2.0, 3.0]);
        assert!((three.half_width.unwrap() - 4.302_653 / 3f64.sqrt()).abs() < 1e-5);
        assert_eq!(three.text(), "2.00 ± 2.48");
        assert_eq!(significant(0.012345), "0.0123");
        assert_eq!(significant(123.456), "123");
        assert_eq!(significant(1234.5), "1234");
        assert_eq!(significant(1.2345e-5), "1.23e-5");
        assert_eq!(significant(-0.5), "-0.500");
        assert_eq!(significant(f64::NAN), "-");
    }
}
