//! The progressive render (`render_progressive`): one variant's samples
//! rendered range by range into one film (`Progressive`), its error measured
//! in every region after each range (`Snapshot`).
//!
//! The power-of-two series reuses samples exactly: the render of `N` spp is
//! the merge of the renders of samples `[0, 1)`, `[1, 2)`, `[2, 4)`, … (the
//! render loop's `first_sample` ranges), so the snapshot at `2^k` spp holds
//! the first `2^k` samples of every pixel of the final image, and the final
//! image is `render --spp N` byte for byte.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use indicatif::ProgressBar;
use render::film::Film;
use render::image_io::Image;
use render::metrics::ErrorMetrics;
use render::renderer::{self, RenderSettings};
use sampling::Sampler;

use super::budget::Budget;
use super::regions::Regions;
use super::session::{LabScene, Prepared};

/// The error of the progressive render at one snapshot.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Samples per pixel so far.
    pub spp: u32,
    /// Render-loop seconds so far.
    pub seconds: f64,
    /// Rays so far.
    pub rays: u64,
    /// The error of the mean against the reference, per region (the whole
    /// image first).
    pub metrics: Vec<ErrorMetrics>,
}

impl Snapshot {
    /// The overall relMSE in region `region`.
    pub fn rel_mse(&self, region: usize) -> f64 {
        self.metrics[region].rel_mse.overall
    }

    /// The overall RMSE in region `region`.
    pub fn rmse(&self, region: usize) -> f64 {
        self.metrics[region].rmse.overall
    }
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

/// What a progressive render is measured against.
pub struct Measured<'a> {
    /// The reference image.
    pub reference: &'a Image,
    /// The regions measured.
    pub regions: &'a Regions,
}

/// Renders `variant` with `seed` within `budget` as renders of samples
/// `[0, 1)`, `[1, 2)`, `[2, 4)`, … merged into one film, measuring the mean
/// (when `measured`) after each, and moving `bar` along (spp, or
/// milliseconds under a time budget). The sampler is built for the budget's
/// spp (a stratified render is fully stratified only at its last snapshot).
pub fn render_progressive(
    scene: &LabScene,
    variant: &Prepared,
    seed: u64,
    budget: Budget,
    measured: Option<&Measured<'_>>,
    cancel: &AtomicBool,
    bar: &ProgressBar,
) -> Result<Progressive> {
    let sampler = Sampler::new(variant.sampler, budget.spp);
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
                &variant.integrator,
                scene.width,
                scene.height,
                &settings,
                cancel,
                |p| match budget.time {
                    Some(_) => {
                        bar.set_position(((seconds + p.elapsed.as_secs_f64()) * 1000.0) as u64)
                    }
                    None => bar.set_position(u64::from(spp + p.spp_done)),
                },
            )
        });
        if outcome.cancelled {
            bail!("interrupted while rendering {}", variant.name);
        }
        film.merge(&outcome.film)
            .context("internal error: film sizes differ")?;
        spp += outcome.spp_done;
        seconds += outcome.elapsed.as_secs_f64();
        rays += outcome.rays;
        if let Some(measured) = measured {
            snapshots.push(Snapshot {
                spp,
                seconds,
                rays,
                metrics: measured
                    .regions
                    .metrics(&film.mean_image(), measured.reference)?,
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
