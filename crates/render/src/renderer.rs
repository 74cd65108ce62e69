//! The parallel render loop: passes of one sample per pixel, tiles in parallel
//! (rayon), added to the film's exact sums — so a render is bit-identical for
//! any thread count, and for any split of its samples into renders that are
//! resumed or merged (see the determinism contract of [`crate::film`]).
//!
//! Sample `i` of pixel `(x, y)` draws its random numbers from
//! `sampler.pixel_sample(seed, y·width + x, i)`: dimensions 0–1 place the
//! sample on the film (inside the pixel for the box filter, around its centre
//! for the others: `film::filter`), the integrator uses the rest
//! (`integrator::dimensions`). Each tile keeps its pixels' sampler keys
//! (`sampling::sampler::PixelKeys`) across passes and starts each sample
//! from them (`Sampler::start_sample`: the same numbers).
//! Between passes the loop calls back with the film (where a caller saves
//! checkpoints) and checks the time budget and the cancel flag; a pass cut
//! short by cancellation is discarded, so the film only ever holds whole
//! passes.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;
use sampling::Sampler;
use sampling::sampler::PixelKeys;

use crate::film::{Film, FilmTile, TileRect};
use crate::geometry::Ray;
use crate::integrator::{Batch, Integrator, Scratch, dimensions};
use crate::world::World;

/// Tile edge in pixels: small enough to balance two cores on a 256² film,
/// large enough that per-tile overhead vanishes.
pub const TILE_SIZE: u32 = 16;

/// What to render. Every field but `spp`, `first_sample`, `seed` and
/// `time_limit` enters the settings fingerprint of saved states
/// ([`crate::render_state::settings_fingerprint`]): an option added here that
/// changes the image (a sampler choice, say) is checked on resume and merge
/// without more code.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Samples per pixel to add (the upper bound when `time_limit` is set).
    pub spp: u32,
    /// Index of the first sample: the render computes samples
    /// `first_sample .. first_sample + spp` of every pixel.
    pub first_sample: u32,
    /// The seed of every random stream.
    pub seed: u64,
    /// Where the numbers come from; built for the whole render's spp, which
    /// stays the same for every `first_sample` range of it.
    pub sampler: Sampler,
    /// Stop at the first pass boundary after this much time.
    pub time_limit: Option<Duration>,
}

/// Progress after each pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Passes (samples per pixel) completed.
    pub spp_done: u32,
    /// Samples per pixel asked for.
    pub spp_total: u32,
    /// Time since the render started.
    pub elapsed: Duration,
}

/// What a render produced.
pub struct RenderOutcome {
    /// The accumulated film (whole passes only).
    pub film: Film,
    /// Samples per pixel it holds.
    pub spp_done: u32,
    /// Rays traced by the completed passes.
    pub rays: u64,
    /// Wall time of the render loop.
    pub elapsed: Duration,
    /// Whether the cancel flag stopped it before `spp` passes.
    pub cancelled: bool,
}

/// Render `world` with `integrator` into a fresh film.
pub fn render(
    world: &World,
    integrator: &Integrator,
    width: u32,
    height: u32,
    settings: &RenderSettings,
    cancel: &AtomicBool,
    mut progress: impl FnMut(Progress),
) -> RenderOutcome {
    render_into(
        world,
        integrator,
        Film::new(width, height),
        settings,
        cancel,
        |_, p| progress(p),
    )
}

/// Add samples `settings.first_sample ..` of every pixel to `film` (a fresh
/// one, or a saved render to resume), calling `after_pass` with the film and
/// the progress after each whole pass. The film must not already hold these
/// samples.
pub fn render_into(
    world: &World,
    integrator: &Integrator,
    mut film: Film,
    settings: &RenderSettings,
    cancel: &AtomicBool,
    mut after_pass: impl FnMut(&Film, Progress),
) -> RenderOutcome {
    let start = Instant::now();
    let width = film.width();
    let rects = film.tiles(TILE_SIZE);
    // In parallel: each tile hashes its pixels' sampler keys.
    let mut tiles: Vec<TileWork> = rects
        .par_iter()
        .map(|&r| TileWork::new(r, width, settings))
        .collect();
    let mut rays = 0u64;
    let mut spp_done = 0;
    let mut cancelled = false;
    while spp_done < settings.spp {
        let index = settings.first_sample + spp_done;
        let pass_rays = AtomicU64::new(0);
        tiles.par_iter_mut().zip(&rects).for_each(|(tile, &rect)| {
            if cancel.load(Ordering::Relaxed) {
                return;
            }
            tile.film.reset(rect);
            let tile_rays = render_tile(world, integrator, tile, rect, width, settings, index);
            pass_rays.fetch_add(tile_rays, Ordering::Relaxed);
        });
        if cancel.load(Ordering::Relaxed) {
            cancelled = true;
            break;
        }
        film.merge_pass(TILE_SIZE, &tiles);
        rays += pass_rays.into_inner();
        spp_done += 1;
        let elapsed = start.elapsed();
        after_pass(
            &film,
            Progress {
                spp_done,
                spp_total: settings.spp,
                elapsed,
            },
        );
        if settings.time_limit.is_some_and(|limit| elapsed >= limit) {
            break;
        }
    }
    RenderOutcome {
        film,
        spp_done,
        rays,
        elapsed: start.elapsed(),
        cancelled,
    }
}

/// A tile's pass: its film tile, its batch (each pixel's sample, camera
/// ray, first hit), the integrator's queues and its pixels' sampler keys
/// (what every sample of a pixel shares), kept across passes so that after
/// the first pass a tile allocates nothing, and no pass hashes the keys.
struct TileWork {
    film: FilmTile,
    batch: Batch,
    scratch: Scratch,
    /// [`sampling::Sampler::pixel_keys`] of each pixel, row-major.
    keys: Vec<PixelKeys>,
    /// Each pixel's sample weight in this pass (filters with negative lobes).
    weights: Vec<f32>,
}

impl AsRef<FilmTile> for TileWork {
    fn as_ref(&self) -> &FilmTile {
        &self.film
    }
}

impl TileWork {
    fn new(rect: TileRect, width: u32, settings: &RenderSettings) -> Self {
        let keys = (rect.y0..rect.y1)
            .flat_map(|y| (rect.x0..rect.x1).map(move |x| y * width + x))
            .map(|pixel| settings.sampler.pixel_keys(settings.seed, pixel))
            .collect();
        Self {
            film: FilmTile::new(rect),
            batch: Batch::new(),
            scratch: Scratch::default(),
            keys,
            weights: Vec::new(),
        }
    }
}

/// Sample `index` of every pixel of `rect`; returns the rays traced. The
/// tile's pixels are one batch: camera rays traced together (coherent:
/// packets for a packet backend), then the integrator's estimates, which trace
/// their own rays in batches.
fn render_tile(
    world: &World,
    integrator: &Integrator,
    work: &mut TileWork,
    rect: TileRect,
    width: u32,
    settings: &RenderSettings,
    index: u32,
) -> u64 {
    let batch = &mut work.batch;
    batch.clear();
    work.weights.clear();
    let filter = &world.pixel_filter;
    // Row-major, the order of the film tile's pixels (and of the keys): one
    // counter for the pixels, the column and row stepped along (no nested
    // iterators).
    let (mut x, mut y) = (rect.x0, rect.y0);
    for keys in &work.keys {
        let (mut sample, jitter) =
            dimensions::film_jitter(&settings.sampler, keys, settings.seed, y * width + x, index);
        let (film_point, weight) = filter.film_point(x, y, jitter);
        if filter.weighted() {
            work.weights.push(weight);
        }
        let camera = if world.camera.has_aperture() {
            let lens = dimensions::aperture(&mut sample);
            world.camera.generate_ray_through(film_point, lens)
        } else {
            world.camera.generate_ray(film_point)
        };
        let ray = Ray {
            origin: camera.origin,
            direction: camera.direction,
            t_max: camera.t_max,
        };
        batch.push_pixel(sample, ray);
        x += 1;
        if x == rect.x1 {
            (x, y) = (rect.x0, y + 1);
        }
    }
    batch.trace_camera_rays(world);
    integrator.estimate_batch(world, batch, &mut work.scratch);
    let estimates = batch.estimates();
    if filter.weighted() {
        let weighted = estimates.iter().zip(&work.weights);
        work.film
            .add_samples(weighted.map(|(e, &weight)| e.radiance * weight));
    } else {
        work.film.add_samples(estimates.iter().map(|e| e.radiance));
    }
    estimates.iter().map(|e| u64::from(e.rays)).sum()
}
