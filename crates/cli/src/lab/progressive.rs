//! The progressive render (`render_progressive`): one technique's samples
//! rendered range by range into one film (`Progressive`), its error measured
//! after each range (`Snapshot`).
//!
//! The power-of-two series reuses samples exactly: the render of `N` spp is
//! the merge of the renders of samples `[0, 1)`, `[1, 2)`, `[2, 4)`, … (the
//! render loop's `first_sample` ranges), so the snapshot at `2^k` spp holds
//! the first `2^k` samples of every pixel of the final image.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use render::film::Film;
use render::image_io::Image;
use render::metrics::{self, ErrorMetrics};
use render::renderer::{self, RenderSettings};
use sampling::Sampler;

use super::budget::Budget;
use super::session::{LabScene, Technique};

/// The error of the progressive render at one snapshot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    /// Samples per pixel so far.
    pub spp: u32,
    /// Render-loop seconds so far.
    pub seconds: f64,
    /// Rays so far.
    pub rays: u64,
    /// The error of the mean against the reference.
    pub metrics: ErrorMetrics,
}

/// A finished progressive render.
pub struct Progressive {
    /// The film of every sample.
    pub film: Film,
    /// Samples per pixel it holds.
    pub spp: u32,
    /// Seconds in the render loop (snapshots not counted).
    pub seconds: f64,
    /// Rays traced.
    pub rays: u64,
    /// The error at spp 1, 2, 4, … and at the final spp (empty without a reference).
    pub snapshots: Vec<Snapshot>,
}

/// Renders `technique` within `budget` as renders of samples `[0, 1)`,
/// `[1, 2)`, `[2, 4)`, … merged into one film, measuring the mean against
/// `reference` (if given) after each. The sampler is built for the budget's
/// spp (a stratified render is fully stratified only at its last snapshot).
pub fn render_progressive(
    scene: &LabScene,
    technique: &Technique,
    seed: u64,
    budget: Budget,
    reference: Option<&Image>,
    cancel: &AtomicBool,
) -> Result<Progressive> {
    let integrator = scene.integrator(technique.strategy);
    let sampler = Sampler::new(technique.sampler, budget.spp);
    let mut film = Film::new(scene.width, scene.height);
    let (mut spp, mut seconds, mut rays) = (0u32, 0.0f64, 0u64);
    let mut snapshots = Vec::new();
    let mut next = 1u32;
    while spp < budget.spp {
        let end = next.min(budget.spp);
        let time_limit = match budget.time {
            Some(total) => {
                let left = total.as_secs_f64() - seconds;
                if left <= 0.0 {
                    break;
                }
                Some(Duration::from_secs_f64(left))
            }
            None => None,
        };
        let settings = RenderSettings {
            spp: end - spp,
            first_sample: spp,
            seed,
            sampler,
            time_limit,
        };
        let outcome = scene.pool.install(|| {
            renderer::render(
                &scene.world,
                &integrator,
                scene.width,
                scene.height,
                &settings,
                cancel,
                |_| {},
            )
        });
        if outcome.cancelled {
            bail!("interrupted while rendering {}", technique.name);
        }
        film.merge(&outcome.film)
            .context("internal error: film sizes differ")?;
        spp += outcome.spp_done;
        seconds += outcome.elapsed.as_secs_f64();
        rays += outcome.rays;
        if let Some(reference) = reference {
            let metrics = metrics::compare(&film.mean_image(), reference)
                .context("internal error: cannot compare with the reference")?;
            snapshots.push(Snapshot {
                spp,
                seconds,
                rays,
                metrics,
            });
        }
        if outcome.spp_done < settings.spp {
            break; // the time ran out inside this range
        }
        next = next.saturating_mul(2);
    }
    Ok(Progressive {
        film,
        spp,
        seconds,
        rays,
        snapshots,
    })
}
