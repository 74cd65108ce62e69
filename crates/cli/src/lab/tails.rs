//! Heavy tails, named (`Tail`): a convergence series whose relMSE rises
//! (by more than [`JUMP`]) from one snapshot to the next although the samples doubled (an unbiased
//! estimator's halves: a rare huge sample — a firefly — landed), or whose
//! fitted RMSE slope is above −0.3 (the N^-1/2 of Monte Carlo is not
//! showing: fireflies, a technique that cannot see a light, or a reference
//! as noisy as the render). The lab prints the warning instead of a slope
//! as if it meant something.

use super::curve::{Curve, Measure};
use super::progressive::{Progressive, Snapshot};

/// A fitted RMSE slope above this is not Monte Carlo convergence.
pub const FLAT_SLOPE: f64 = -0.3;

/// A relMSE this many times the previous one, at twice the samples, is a
/// jump (an unbiased estimator's would be about ½; 1.1, not 1, so that a
/// render at the reference's noise floor, whose relMSE wobbles, is not flagged).
pub const JUMP: f64 = 1.1;

/// What is wrong with a convergence series.
#[derive(Clone, Debug, PartialEq)]
pub enum Tail {
    /// relMSE rose from `from` to `to` at `spp`, in `runs` of the runs
    /// (the first such run's figures).
    Jump {
        /// The spp of the snapshot where it rose.
        spp: u32,
        /// relMSE before.
        from: f64,
        /// relMSE after.
        to: f64,
        /// In how many runs relMSE rose somewhere.
        runs: usize,
        /// Of how many runs.
        of: usize,
    },
    /// The fitted RMSE slope (of the mean over runs) is above [`FLAT_SLOPE`].
    Flat {
        /// The slope.
        slope: f64,
    },
}

impl Tail {
    /// One sentence.
    pub fn describe(&self) -> String {
        match self {
            Self::Jump {
                spp,
                from,
                to,
                runs,
                of,
            } => {
                let many = if *of > 1 {
                    format!(" (in {runs} of {of} runs)")
                } else {
                    String::new()
                };
                format!(
                    "heavy tail: relMSE rose from {from:.3e} to {to:.3e} at {spp} spp although \
                     the samples doubled{many}: a rare huge sample (fireflies, or a pixel on the edge of \
                     a light seen directly: --exclude-emitters)"
                )
            }
            Self::Flat { slope } => format!(
                "heavy tail: RMSE slope {slope:+.2} is above {FLAT_SLOPE}: not converging as \
                 N^-1/2 here (fireflies, a light the technique cannot see, or the reference's \
                 own noise); the slope means nothing"
            ),
        }
    }
}

/// The heavy-tail signs of `runs` (one per seed) in `region`, whose curve
/// over the runs is `curve`.
pub fn tails(runs: &[Progressive], curve: &Curve, region: usize) -> Vec<Tail> {
    let mut found = Vec::new();
    let jumps: Vec<Tail> = runs
        .iter()
        .filter_map(|r| jump(&r.snapshots, region))
        .collect();
    if let Some(Tail::Jump { spp, from, to, .. }) = jumps.first() {
        found.push(Tail::Jump {
            spp: *spp,
            from: *from,
            to: *to,
            runs: jumps.len(),
            of: runs.len(),
        });
    }
    if let Some(slope) = curve.slope(Measure::Rmse)
        && slope > FLAT_SLOPE
    {
        found.push(Tail::Flat { slope });
    }
    found
}

/// The first rise of relMSE at a doubling of the samples, if any.
fn jump(snapshots: &[Snapshot], region: usize) -> Option<Tail> {
    snapshots.windows(2).find_map(|pair| {
        let (a, b) = (&pair[0], &pair[1]);
        let (from, to) = (a.rel_mse(region), b.rel_mse(region));
        // Only between doublings (the last snapshot may add fewer samples).
        (b.spp >= 2 * a.spp && to > JUMP * from).then_some(Tail::Jump {
            spp: b.spp,
            from,
            to,
            runs: 1,
            of: 1,
        })
    })
}

#[cfg(test)]
mod tests {
    use render::metrics::ErrorMetrics;

    use super::*;

    fn snapshot(spp: u32, rel_mse: f64) -> Snapshot {
        let mut metrics = ErrorMetrics::default();
        metrics.rel_mse.overall = rel_mse;
        metrics.rmse.overall = rel_mse.sqrt();
        Snapshot {
            spp,
            seconds: f64::from(spp),
            rays: 0,
            metrics: vec![metrics],
        }
    }

    #[test]
    fn jumps_and_flat_slopes_are_found() {
        let clean: Vec<Snapshot> = (0..6)
            .map(|k| snapshot(1 << k, 1.0 / f64::from(1 << k)))
            .collect();
        assert_eq!(jump(&clean, 0), None);
        let mut spiky = clean.clone();
        spiky[3] = snapshot(8, 0.9);
        assert!(matches!(jump(&spiky, 0), Some(Tail::Jump { spp: 8, .. })));
        let flat: Vec<Snapshot> = (0..6).map(|k| snapshot(1 << k, 1.0)).collect();
        let run = |snapshots: Vec<Snapshot>| Progressive {
            film: render::film::Film::new(1, 1),
            spp: 32,
            seconds: 1.0,
            rays: 0,
            snapshots,
        };
        let runs = [run(flat)];
        let curve = Curve::of("x", sampling::SamplerKind::Independent, &runs, 0);
        assert_eq!(tails(&runs, &curve, 0), vec![Tail::Flat { slope: 0.0 }]);
        let runs = [run(clean)];
        let curve = Curve::of("x", sampling::SamplerKind::Independent, &runs, 0);
        assert!(tails(&runs, &curve, 0).is_empty());
    }
}
