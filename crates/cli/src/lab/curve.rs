//! One variant's convergence in one region (`Curve`): at each snapshot (1,
//! 2, 4, … spp) its RMSE and relMSE over the runs of every seed, as means
//! with their 95 % intervals ([`Interval`]); the fitted log-log slopes of
//! the means; and what the plots and tables need to say of it.

use sampling::SamplerKind;
use sampling::stats::log_log_slope;

use super::interval::Interval;
use super::progressive::{Progressive, Snapshot};

/// The curve at one snapshot, over the runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Samples per pixel (the same in every run).
    pub spp: u32,
    /// Mean render-loop seconds so far.
    pub seconds: f64,
    /// Mean rays so far.
    pub rays: f64,
    /// RMSE.
    pub rmse: Interval,
    /// relMSE.
    pub rel_mse: Interval,
    /// MAE.
    pub mae: Interval,
}

/// The two measures plotted and fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Root mean squared error.
    Rmse,
    /// Relative mean squared error.
    RelMse,
}

impl Measure {
    /// The measure at a point.
    pub fn of(self, point: &CurvePoint) -> Interval {
        match self {
            Self::Rmse => point.rmse,
            Self::RelMse => point.rel_mse,
        }
    }

    /// Its name in plots.
    pub fn label(self) -> &'static str {
        match self {
            Self::Rmse => "RMSE",
            Self::RelMse => "relMSE",
        }
    }

    /// The log-log slope against spp of an unbiased Monte Carlo estimator:
    /// −1/2 for RMSE, −1 for relMSE (a mean of squares).
    pub fn ideal_slope(self) -> f64 {
        match self {
            Self::Rmse => -0.5,
            Self::RelMse => -1.0,
        }
    }

    /// The slope of an Owen-scrambled Sobol estimate of a discontinuous 2D
    /// integrand (a light's or an occluder's edge): RMSE ∝ N^-3/4 (Owen
    /// 1997; smooth integrands converge faster, up to N^-3/2).
    pub fn sobol_slope(self) -> f64 {
        1.5 * self.ideal_slope()
    }
}

/// One variant's series in one region.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The variant's name.
    pub name: String,
    /// Whether its numbers are Sobol points (its expected slope is steeper).
    pub sobol: bool,
    /// The snapshots every run holds at the same spp.
    pub points: Vec<CurvePoint>,
}

impl Curve {
    /// The curve of `runs` (one per seed) in `region`: their snapshots at
    /// the spp all of them reached, averaged.
    pub fn of(name: &str, sampler: SamplerKind, runs: &[Progressive], region: usize) -> Self {
        let Some(first) = runs.first() else {
            return Self {
                name: name.into(),
                sobol: sampler == SamplerKind::Sobol,
                points: Vec::new(),
            };
        };
        let points = first
            .snapshots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                let at: Vec<&Snapshot> = runs
                    .iter()
                    .map(|r| r.snapshots.get(i).filter(|t| t.spp == s.spp))
                    .collect::<Option<_>>()?;
                let mean = |f: fn(&Snapshot) -> f64| {
                    at.iter().map(|s| f(s)).sum::<f64>() / at.len() as f64
                };
                Some(CurvePoint {
                    spp: s.spp,
                    seconds: mean(|s| s.seconds),
                    rays: mean(|s| s.rays as f64),
                    rmse: Interval::of(at.iter().map(|s| s.rmse(region))),
                    rel_mse: Interval::of(at.iter().map(|s| s.rel_mse(region))),
                    mae: Interval::of(at.iter().map(|s| s.metrics[region].mae.overall)),
                })
            })
            .collect();
        Self {
            name: name.into(),
            sobol: sampler == SamplerKind::Sobol,
            points,
        }
    }

    /// `(spp, mean of measure)` at the points with a positive, finite mean:
    /// what a log axis can show.
    pub fn plotted(&self, measure: Measure) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|p| (f64::from(p.spp), measure.of(p).mean))
            .filter(|&(_, y)| y > 0.0 && y.is_finite())
            .collect()
    }

    /// The fitted log-log slope of the mean of `measure` against spp;
    /// `None` without two plotted points at distinct spp.
    pub fn slope(&self, measure: Measure) -> Option<f64> {
        let (spp, errors): (Vec<f64>, Vec<f64>) = self.plotted(measure).into_iter().unzip();
        log_log_slope(&spp, &errors).ok()
    }
}
