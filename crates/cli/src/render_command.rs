//! `mcrender render`: load, build, render in passes, write the image (and
//! optionally the variance, statistics and the film state — periodically as a
//! checkpoint); on SIGINT/SIGTERM write what the completed passes hold and exit
//! non-zero. `--resume` continues a saved state, `--spp-range` renders one
//! share of a render split over processes (see `mcrender merge`).

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use render::accel::{AccelError, AccelKind};
use render::film::Film;
use render::image_io::WriteOptions;
use render::integrator::{Integrator, Strategy};
use render::render_state::{
    RenderIdentity, SampleSet, StateHeader, scene_fingerprint, settings_fingerprint,
};
use render::renderer::{self, RenderSettings};
use render::world::World;
use sampling::Sampler;

use crate::output::{check_distinct, check_output, write_film_images};
use crate::render_options::RenderOptions;
use crate::scene_args::SceneArgs;
use crate::significant;
use crate::state_file::{StateLock, read_state, write_state};
use crate::workers::{UNBOUNDED_SPP, cancel_flag, thread_pool};

/// Options of `mcrender render`; command-line values override the scene file's.
#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output image: .exr (linear float), .pfm, .hdr or .png (sRGB).
    /// Default: the scene's name with .exr.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Samples per pixel. With --spp-range: the whole render's count, over
    /// which the stratified sampler lays its strata (default: the scene's).
    #[arg(long, allow_negative_numbers = true)]
    spp: Option<u32>,
    /// Render exactly samples A to B−1 of every pixel (instead of 0 to spp−1):
    /// one share of a render split over processes, for `mcrender merge`.
    #[arg(long, value_name = "A..B", value_parser = parse_spp_range)]
    spp_range: Option<Range<u32>>,
    /// Save the film state to FILE (atomically) every --checkpoint-every
    /// seconds, on SIGINT/SIGTERM and at the end; read by --resume and
    /// `mcrender merge`.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints, saved at pass boundaries (0: every pass).
    /// Default 60.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    checkpoint_every: Option<f64>,
    /// Continue the render saved in FILE (same scene and options) up to the
    /// requested samples; checkpoints go on to FILE unless --checkpoint is given.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Render until SECONDS have passed (stopping at the first pass boundary
    /// after them); `--spp` caps it, the scene's spp does not. An EXR
    /// output says the spp it holds (header attribute `spp`).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    time: Option<f64>,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    seed: u64,
    /// Worker threads, 1 to 1024 (default: all cores). The image does not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    threads: Option<usize>,
    /// Acceleration backend (default: embree in builds with `--features
    /// embree`, else bvh8). The image does not depend on it.
    #[arg(long, value_enum)]
    accel: Option<AccelName>,
    /// Also write the per-pixel variance of the mean to FILE.
    #[arg(long, value_name = "FILE")]
    variance: Option<PathBuf>,
    /// Write render statistics as JSON to FILE.
    #[arg(long, value_name = "FILE.json")]
    stats: Option<PathBuf>,
    #[command(flatten)]
    options: RenderOptions,
    /// Exposure in stops applied to PNG output.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
}

/// `--accel` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum AccelName {
    /// Our 8-wide BVH (pure Rust).
    Bvh8,
    /// Embree 3 (builds with `--features embree` only).
    Embree,
}

impl From<AccelName> for AccelKind {
    fn from(name: AccelName) -> Self {
        match name {
            AccelName::Bvh8 => Self::Bvh8,
            AccelName::Embree => Self::Embree,
        }
    }
}

/// Run `mcrender render`.
pub fn run(args: &RenderArgs) -> Result<ExitCode> {
    let load_start = Instant::now();
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(args.scene.scene.as_deref()));
    check_output(&output, true)?;
    if let Some(path) = &args.variance {
        check_output(path, true)?;
    }
    if let Some(path) = &args.stats {
        check_output(path, false)?;
    }
    let checkpoint = args.checkpoint.as_ref().or(args.resume.as_ref());
    if let Some(path) = checkpoint {
        check_output(path, false)?;
    }
    if args.checkpoint_every.is_some() && checkpoint.is_none() {
        bail!("--checkpoint-every needs --checkpoint FILE (or --resume FILE)");
    }
    let checkpoint_every = checkpoint_interval(args.checkpoint_every)?;
    if !args.exposure.is_finite() {
        bail!(
            "--exposure must be a finite number of stops, got {}",
            args.exposure
        );
    }
    let (loaded, inputs) = render::input::recording(|| args.scene.load());
    let loaded = loaded?;
    check_outputs_distinct(args, &output, checkpoint, &inputs)?;
    // Held until the render ends: no second process saves to this state.
    let _lock = checkpoint
        .map(|path| StateLock::acquire(path))
        .transpose()?;
    let mut scene = loaded.scene;
    if let Some(spp) = args.spp {
        scene.spp = spp;
    } else if args.time.is_some() && args.spp_range.is_none() {
        // `--time` alone: the time decides, not the scene's spp.
        scene.spp = UNBOUNDED_SPP;
    }
    let unbounded = scene.spp == UNBOUNDED_SPP && args.spp_range.is_none();
    let requested = match &args.spp_range {
        Some(range) => range.clone(),
        None if scene.spp == 0 => bail!("--spp must be at least 1"),
        None => 0..scene.spp,
    };
    args.options.configure(&mut scene)?;
    let time_limit = crate::workers::time_budget(args.time)?;
    let load_seconds = load_start.elapsed().as_secs_f64();

    let accel = args.accel.map_or_else(AccelKind::default, AccelKind::from);
    if !accel.is_available() {
        bail!(
            "--accel {}: {}",
            accel.name(),
            AccelError::Unavailable(accel)
        );
    }
    let pool = thread_pool(args.threads)?;
    let build_start = Instant::now();
    let world = pool.install(|| World::build_with(&scene, accel))?;
    let build_seconds = build_start.elapsed().as_secs_f64();
    let integrator = args.options.integrator(&scene, &world)?;

    let (width, height) = scene.film.image_size();
    let mut settings = RenderSettings {
        spp: 0,
        first_sample: requested.start,
        seed: args.seed,
        sampler: Sampler::new(scene.sampler, scene.spp),
        time_limit,
    };
    let identity = RenderIdentity {
        width,
        height,
        seed: args.seed,
        scene: scene_fingerprint(&scene),
        settings: settings_fingerprint(&integrator, &settings),
    };
    let (film, next) = match &args.resume {
        Some(path) => resume(path, &identity, &requested)?,
        None => (Film::new(width, height), requested.start),
    };
    settings.first_sample = next;
    settings.spp = requested.end - next;

    let cancel = cancel_flag()?;
    let bar = match time_limit {
        Some(limit) if unbounded => progress_bar_timed(limit),
        _ => progress_bar(requested.len() as u64),
    };
    let mut header = StateHeader {
        identity,
        requested: requested.clone(),
        samples: SampleSet::from_range(requested.start..next),
    };
    let mut last_checkpoint = Instant::now();
    let mut checkpoint_failed = false;
    let outcome = pool.install(|| {
        renderer::render_into(&world, &integrator, film, &settings, &cancel, |film, p| {
            let samples = p.spp_done as f64 * width as f64 * height as f64;
            if unbounded {
                bar.set_position(p.elapsed.as_millis() as u64);
            } else {
                bar.set_position((next - requested.start + p.spp_done) as u64);
            }
            bar.set_message(format!(
                "{} spp, {} Msamples/s",
                next - requested.start + p.spp_done,
                significant(samples / p.elapsed.as_secs_f64() / 1e6)
            ));
            let Some(path) = checkpoint else { return };
            if checkpoint_failed || last_checkpoint.elapsed() < checkpoint_every {
                return;
            }
            header.samples = SampleSet::from_range(requested.start..next + p.spp_done);
            if let Err(error) = write_state(path, &header, film) {
                // Keep rendering: the image is still worth having; the
                // final save reports the error.
                bar.suspend(|| eprintln!("mcrender: warning: checkpoint: {error:#}"));
                checkpoint_failed = true;
            }
            last_checkpoint = Instant::now();
        })
    });
    bar.finish_and_clear();
    let end = next + outcome.spp_done;
    let spp_held = end - requested.start;
    if spp_held == 0 {
        // An empty film would overwrite a previous image with black.
        eprintln!(
            "mcrender: interrupted before the first pass completed: wrote nothing (0 spp of {})",
            requested.len()
        );
        return Ok(ExitCode::from(130));
    }

    let options = WriteOptions {
        exposure_stops: args.exposure,
        // Under --time the count is the time's: the file says it.
        spp: args.time.map(|_| spp_held),
    };
    write_film_images(&outcome.film, &output, args.variance.as_deref(), &options)?;
    header.samples = SampleSet::from_range(requested.start..end);
    if let Some(path) = checkpoint {
        write_state(path, &header, &outcome.film)?;
    }
    let render_seconds = outcome.elapsed.as_secs_f64();
    let per_sample = estimator_samples(&integrator, &world);
    let samples = outcome.spp_done as u64 * width as u64 * height as u64;
    if let Some(path) = &args.stats {
        let stats = serde_json::json!({
            "scene": scene.source,
            "output": output.display().to_string(),
            "width": width,
            "height": height,
            "spp": spp_held,
            "spp_requested": (!unbounded).then_some(requested.len()),
            "time_limit_seconds": args.time,
            "spp_this_run": outcome.spp_done,
            "samples_held": header.samples.to_string(),
            "seed": args.seed,
            "sampler": scene.sampler.name(),
            "threads": pool.current_num_threads(),
            "integrator": crate::settings_json::integrator(&integrator),
            "accel": accel.name(),
            "seconds": { "load": load_seconds, "bvh_build": build_seconds, "render": render_seconds },
            "primitives": world.primitive_count(),
            "degenerate_triangles_skipped": loaded.degenerate_triangles,
            "rays": outcome.rays,
            "mrays_per_second": outcome.rays as f64 / render_seconds / 1e6,
            "samples": samples,
            "msamples_per_second": samples as f64 / render_seconds / 1e6,
            "estimator_samples_per_sample": per_sample,
            "mestimator_samples_per_second": per_sample.map(|n| n as f64 * samples as f64 / render_seconds / 1e6),
            "rejected_samples": outcome.film.rejected_samples(),
            "cancelled": outcome.cancelled,
        });
        std::fs::write(path, serde_json::to_string_pretty(&stats)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    warn_about_rejected(&outcome.film);
    let saved = checkpoint.map_or_else(String::new, |p| format!(" and {}", p.display()));
    if outcome.cancelled {
        eprintln!(
            "mcrender: interrupted: wrote the {spp_held} completed spp of {} to {}{saved}",
            requested.len(),
            output.display()
        );
        return Ok(ExitCode::from(130));
    }
    if outcome.spp_done == 0 {
        eprintln!(
            "mcrender: the resumed state already holds all {spp_held} spp → {}{saved}",
            output.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let estimator = per_sample.filter(|&n| n > 1).map_or_else(String::new, |n| {
        format!(
            "; {} M light and direction samples/s, {n} per pixel sample",
            significant(n as f64 * samples as f64 / render_seconds / 1e6)
        )
    });
    eprintln!(
        "mcrender: {} spp in {:.2} s ({} Msamples/s{estimator}) → {}{saved}",
        outcome.spp_done,
        render_seconds,
        significant(samples as f64 / render_seconds / 1e6),
        output.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The light and direction samples one pixel sample of the direct
/// integrator draws (per-light allocation: every light's; `ris`: every
/// candidate, and its BSDF samples), `None` for the other integrators: what "samples per second"
/// means to an estimator.
pub fn estimator_samples(integrator: &Integrator, world: &World) -> Option<u64> {
    let Integrator::Direct(s) = integrator else {
        return None;
    };
    let lights = u64::from(s.light_samples_per_point(world.lights().len()));
    let candidates = if s.strategy == Strategy::Ris {
        u64::from(s.ris.candidates)
    } else {
        1
    };
    let light = if s.strategy.samples_lights() {
        lights * candidates
    } else {
        0
    };
    // `mis` and `ris` add their BSDF samples to the light samples.
    let directions =
        if s.strategy.samples_lights() && !matches!(s.strategy, Strategy::Mis | Strategy::Ris) {
            0
        } else {
            u64::from(s.bsdf_samples)
        };
    Some(light + directions)
}

/// Says how many samples the film rejected, if any.
pub fn warn_about_rejected(film: &Film) {
    let rejected = film.rejected_samples();
    if rejected > 0 {
        eprintln!(
            "mcrender: warning: {rejected} samples rejected (NaN, infinite or beyond ±{})",
            render::film::MAX_SAMPLE
        );
    }
}

/// Refuses outputs that are one file (`-o`, `--variance`, `--stats`, the
/// checkpoint) or that would overwrite an input: the files the scene load
/// read (`inputs`), and `--resume`'s state, which only the checkpoint may
/// replace.
fn check_outputs_distinct(
    args: &RenderArgs,
    output: &Path,
    checkpoint: Option<&PathBuf>,
    inputs: &[PathBuf],
) -> Result<()> {
    let mut outputs = vec![("-o", output)];
    outputs.extend(args.variance.as_deref().map(|p| ("--variance", p)));
    outputs.extend(args.stats.as_deref().map(|p| ("--stats", p)));
    check_distinct(&outputs, &[inputs, args.resume.as_slice()].concat())?;
    if let Some(path) = checkpoint {
        let flag = if args.checkpoint.is_some() {
            "--checkpoint"
        } else {
            "--resume"
        };
        outputs.push((flag, path));
        check_distinct(&outputs, inputs)?;
    }
    Ok(())
}

/// The film saved in `path` and the next sample to render, after checking
/// that it is a render of `identity` holding the start of `requested`.
fn resume(path: &Path, identity: &RenderIdentity, requested: &Range<u32>) -> Result<(Film, u32)> {
    let state = read_state(path)?;
    if let Some(mismatch) = identity.mismatch(&state.header.identity) {
        bail!(
            "{}: cannot resume: {}",
            path.display(),
            mismatch.describe("the file", "this command")
        );
    }
    let next = match state.header.samples.ranges() {
        [] => requested.start,
        [held] if held.start == requested.start && held.end <= requested.end => held.end,
        _ => bail!(
            "{}: cannot resume: it holds samples {}, not a start of the requested {}..{}",
            path.display(),
            state.header.samples,
            requested.start,
            requested.end
        ),
    };
    Ok((state.film, next))
}

/// `A..B` with A < B: samples A to B − 1.
fn parse_spp_range(text: &str) -> Result<Range<u32>, String> {
    let bounds = text
        .split_once("..")
        .and_then(|(a, b)| Some((a.trim().parse::<u32>().ok()?, b.trim().parse::<u32>().ok()?)));
    match bounds {
        Some((a, b)) if a < b => Ok(a..b),
        Some((a, b)) => Err(format!(
            "`{text}` is empty: A..B needs A < B, got {a} ≥ {b}"
        )),
        None => Err(format!(
            "expected A..B (samples A to B−1, non-negative integers), got `{text}`"
        )),
    }
}

/// The `--checkpoint-every` interval: 0 to 10⁹ seconds, 60 by default.
fn checkpoint_interval(seconds: Option<f64>) -> Result<Duration> {
    match seconds.unwrap_or(60.0) {
        s if s.is_finite() && (0.0..1e9).contains(&s) => Ok(Duration::from_secs_f64(s)),
        s => bail!("--checkpoint-every must be a number of seconds from 0 to 1e9, got {s}"),
    }
}

/// `scene.exr` next to where the user is, named after the scene file.
fn default_output(scene: Option<&Path>) -> PathBuf {
    let stem = scene.and_then(|p| p.file_stem()).map_or_else(
        || "cornell-box".into(),
        |s| s.to_string_lossy().into_owned(),
    );
    PathBuf::from(format!("{stem}.exr"))
}

/// A progress bar over the time budget (`--time` alone), with throughput,
/// on a terminal; hidden otherwise.
fn progress_bar_timed(limit: Duration) -> ProgressBar {
    let bar =
        ProgressBar::with_draw_target(Some(limit.as_millis() as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {elapsed} of the time budget  {msg}")
            .expect("the template is valid"),
    );
    bar
}

/// A progress bar with ETA and throughput on a terminal; hidden otherwise.
fn progress_bar(spp: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(spp), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} spp  {elapsed} (ETA {eta})  {msg}")
            .expect("the template is valid"),
    );
    bar
}
