//! How much one lab render may do (`Budget`): equal samples or equal time.

use std::time::Duration;

use anyhow::{Result, bail};

use super::reference::REFERENCE_FACTOR;

pub use crate::workers::UNBOUNDED_SPP as UNBOUNDED;

/// How much one render may do: `spp` samples per pixel at most, and at most
/// `time` (stopping at the first pass boundary past it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Samples per pixel (the cap when `time` is set).
    pub spp: u32,
    /// Wall time of the render loop.
    pub time: Option<Duration>,
}

impl Budget {
    /// The budget from `--spp` and `--time`; without either, the scene's spp.
    /// With `--time` alone the spp are unbounded.
    pub fn from_options(spp: Option<u32>, time: Option<f64>, scene_spp: u32) -> Result<Self> {
        let time = crate::workers::time_budget(time)?;
        let spp = match (spp, time) {
            (Some(0), _) => bail!("--spp must be at least 1"),
            (Some(n), _) => n,
            (None, Some(_)) => UNBOUNDED,
            (None, None) if scene_spp == 0 => bail!("--spp must be at least 1"),
            (None, None) => scene_spp,
        };
        Ok(Self { spp, time })
    }

    /// The budget of a reference: `spp` when given (`--reference-spp`), else
    /// [`REFERENCE_FACTOR`] times the spp and the time.
    pub fn reference(&self, spp: Option<u32>) -> Self {
        match spp {
            Some(spp) => Self { spp, time: None },
            None => Self {
                spp: self.spp.saturating_mul(REFERENCE_FACTOR).min(UNBOUNDED),
                time: self.time.map(|t| t * REFERENCE_FACTOR),
            },
        }
    }

    /// "1024 spp" or "16× the budget: 8 s", for the reference's message.
    pub fn describe_reference(&self) -> String {
        match self.time {
            None => format!("{} spp", self.spp),
            Some(t) => format!("{:.3} s", t.as_secs_f64()),
        }
    }

    /// "64 spp" or "2.5 s" (and its spp cap when one was given), for reports.
    pub fn describe(&self) -> String {
        match self.time {
            None => format!("equal samples: {} spp", self.spp),
            Some(t) if self.spp < UNBOUNDED => {
                format!(
                    "equal time: {:.3} s (at most {} spp)",
                    t.as_secs_f64(),
                    self.spp
                )
            }
            Some(t) => format!("equal time: {:.3} s", t.as_secs_f64()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets() {
        let b = Budget::from_options(None, None, 64).unwrap();
        assert_eq!((b.spp, b.time), (64, None));
        assert_eq!(b.reference(None).spp, 64 * REFERENCE_FACTOR);
        assert_eq!(b.reference(Some(5)), Budget { spp: 5, time: None });
        assert!(Budget::from_options(Some(0), None, 64).is_err());
        assert!(Budget::from_options(None, Some(-1.0), 64).is_err());
        assert!(Budget::from_options(None, Some(f64::NAN), 64).is_err());
        let t = Budget::from_options(None, Some(0.5), 64).unwrap();
        assert_eq!(t.time, Some(Duration::from_millis(500)));
        assert_eq!(t.reference(None).time, Some(Duration::from_secs(8)));
    }
}
