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
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use render::accel::{AccelError, AccelKind};
use render::film::Film;
use render::image_io::WriteOptions;
use render::integrator::{
    DirectSettings, DirectionSampler, Integrator, LightAllocation, PathSettings, RisSettings,
    RisSource, Strategy,
};
use render::light::LightSampling;
use render::limits::MAX_TECHNIQUE_SAMPLES;
use render::render_state::{
    RenderIdentity, SampleSet, StateHeader, scene_fingerprint, settings_fingerprint,
};
use render::renderer::{self, RenderSettings};
use render::scene::{FilterDescription, IntegratorKind};
use render::world::{LightPick, World};
use sampling::mis::Heuristic;
use sampling::{Sampler, SamplerKind};

use crate::output::{check_distinct, check_output, write_film_images};
use crate::scene_args::SceneArgs;
use crate::state_file::{StateLock, read_state, write_state};
use crate::workers::{cancel_flag, thread_pool};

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
    /// Stop at the first pass (1 spp) boundary after SECONDS; `--spp` caps it.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    time: Option<f64>,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    seed: u64,
    /// Sampler: independent, stratified or sobol (default: the scene's, else independent).
    #[arg(long, value_parser = SamplerKind::parse)]
    sampler: Option<SamplerKind>,
    /// Worker threads, 1 to 1024 (default: all cores). The image does not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    threads: Option<usize>,
    /// Integrator, overriding the scene's.
    #[arg(long, value_parser = integrator_parser())]
    integrator: Option<IntegratorKind>,
    /// Acceleration backend (default: embree in builds with `--features
    /// embree`, else bvh8). The image does not depend on it.
    #[arg(long, value_enum)]
    accel: Option<AccelName>,
    /// Maximum path segments (Mitsuba's max_depth: 1 emitters, 2 direct, −1 unbounded).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(i32).range(-1..))]
    max_depth: Option<i32>,
    /// Also write the per-pixel variance of the mean to FILE.
    #[arg(long, value_name = "FILE")]
    variance: Option<PathBuf>,
    /// Write render statistics as JSON to FILE.
    #[arg(long, value_name = "FILE.json")]
    stats: Option<PathBuf>,
    #[command(flatten)]
    direct: DirectArgs,
    #[command(flatten)]
    path: PathArgs,
    #[command(flatten)]
    ris: RisArgs,
    /// Exposure in stops applied to PNG output.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
}

/// The knobs of the direct-lighting estimators (`--integrator direct`).
#[derive(Args, Debug)]
struct DirectArgs {
    /// Direct-lighting estimator (implies `--integrator direct`).
    #[arg(long, value_parser = Strategy::parse)]
    strategy: Option<Strategy>,
    /// Light samples per shading point (per light with `--light-allocation
    /// per-light`), at most 65536 in all.
    #[arg(long, value_name = "N", value_parser = technique_samples)]
    light_samples: Option<u32>,
    /// Direction samples per shading point (BSDF, hemisphere, cosine, θ/φ;
    /// the BSDF half of `mis`), at most 65536.
    #[arg(long, value_name = "N", value_parser = technique_samples)]
    bsdf_samples: Option<u32>,
    /// Spread light samples over every light, or draw N lights in total.
    #[arg(long, value_enum)]
    light_allocation: Option<AllocationName>,
    /// Distribution that picks lights with `--light-allocation total`.
    #[arg(long, value_enum)]
    light_pick: Option<PickName>,
    /// MIS heuristic (default: power, β = 2).
    #[arg(long, value_enum)]
    mis_heuristic: Option<HeuristicName>,
    /// Exponent β > 0 of the power heuristic (default 2). Given alone it
    /// selects the power heuristic; with `--mis-heuristic balance` (which has
    /// no exponent) it is refused.
    #[arg(long, value_name = "B")]
    mis_beta: Option<f32>,
}

/// The teaching knobs of the path tracer (`--integrator path`).
#[derive(Args, Debug)]
struct PathArgs {
    /// Next-event estimation at every vertex (off: pure BSDF sampling, emission on hit).
    #[arg(long, value_enum)]
    nee: Option<Switch>,
    /// How bounce directions are drawn.
    #[arg(long, value_enum)]
    bounce: Option<BounceName>,
    /// How next-event estimation samples a light.
    #[arg(long, value_enum)]
    nee_sampling: Option<NeeSamplingName>,
}

/// `on` / `off`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum Switch {
    /// Enabled.
    On,
    /// Disabled.
    Off,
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

/// `--bounce` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum BounceName {
    /// Uniform on the hemisphere.
    Uniform,
    /// ∝ cos θ.
    Cosine,
    /// The material's sampling.
    Bsdf,
}

/// `--nee-sampling` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum NeeSamplingName {
    /// Uniform points on the light.
    Area,
    /// Uniform in the light's solid angle where available.
    SolidAngle,
    /// Solid angle for spheres and for polygons that look large, area otherwise.
    Auto,
    /// Resampled from `--ris-candidates` candidates (each drawn as `auto`
    /// draws; `--ris-source`).
    Ris,
}

/// The candidates of resampled importance sampling (`--strategy ris`,
/// `--nee-sampling ris`).
#[derive(Args, Debug)]
struct RisArgs {
    /// Candidates per resampled sample (default 4).
    #[arg(long, value_name = "M", value_parser = clap::value_parser!(u32).range(1..=65536))]
    ris_candidates: Option<u32>,
    /// Where the candidates come from: light sampling (default), or mis,
    /// light and BSDF sampling in turn.
    #[arg(long, value_parser = RisSource::parse)]
    ris_source: Option<RisSource>,
}

impl RisArgs {
    /// `settings` with the command line's candidates and source applied.
    fn apply(&self, mut settings: RisSettings) -> RisSettings {
        if let Some(m) = self.ris_candidates {
            settings.candidates = m;
        }
        if let Some(source) = self.ris_source {
            settings.source = source;
        }
        settings
    }

    /// Whether any was given.
    fn any(&self) -> bool {
        self.ris_candidates.is_some() || self.ris_source.is_some()
    }
}

impl PathArgs {
    /// Apply the command-line knobs (and `--light-pick`, and the candidates
    /// of `--nee-sampling ris`) to the path settings.
    fn apply(
        &self,
        settings: &mut PathSettings,
        pick: Option<LightPick>,
        ris: &RisArgs,
    ) -> Result<()> {
        if ris.any() && !matches!(self.nee_sampling, Some(NeeSamplingName::Ris)) {
            bail!("--ris-candidates and --ris-source apply to --nee-sampling ris");
        }
        if let Some(nee) = self.nee {
            settings.nee = nee == Switch::On;
        }
        if let Some(bounce) = self.bounce {
            settings.bounce = match bounce {
                BounceName::Uniform => DirectionSampler::UniformHemisphere,
                BounceName::Cosine => DirectionSampler::Cosine,
                BounceName::Bsdf => DirectionSampler::Bsdf,
            };
        }
        if let Some(sampling) = self.nee_sampling {
            settings.light_sampling = match sampling {
                NeeSamplingName::Area => LightSampling::Area,
                NeeSamplingName::SolidAngle => LightSampling::SolidAngle,
                NeeSamplingName::Auto | NeeSamplingName::Ris => LightSampling::Auto,
            };
            settings.nee_ris = (matches!(sampling, NeeSamplingName::Ris))
                .then(|| ris.apply(RisSettings::default()));
        }
        if let Some(pick) = pick {
            settings.light_pick = pick;
        }
        Ok(())
    }

    /// Whether any path-tracing knob was given.
    fn any(&self) -> bool {
        self.nee.is_some() || self.bounce.is_some() || self.nee_sampling.is_some()
    }
}

/// `--light-allocation` values.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum AllocationName {
    /// N samples of every light.
    PerLight,
    /// N samples in total.
    Total,
}

/// `--light-pick` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum PickName {
    /// Every light equally likely.
    Uniform,
    /// ∝ emitted power.
    Power,
    /// ∝ surface area.
    Area,
    /// ∝ what each light can bring to the shading point, by the light BVH
    /// (lights at infinity beside it).
    Bvh,
}

/// `--mis-heuristic` values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum HeuristicName {
    /// (n p)^β / Σ (n p)^β, β from `--mis-beta` (default 2).
    Power,
    /// n p / Σ n p.
    Balance,
}

impl DirectArgs {
    /// Apply the command-line knobs (and the candidates of `ris`) to the
    /// scene's direct settings.
    fn apply(&self, settings: &mut DirectSettings, ris: &RisArgs) -> Result<()> {
        if let Some(strategy) = self.strategy {
            settings.strategy = strategy;
        }
        if settings.strategy == Strategy::Ris {
            settings.ris = ris.apply(settings.ris);
            if self.light_allocation == Some(AllocationName::PerLight) {
                bail!(
                    "ris draws its candidates from every light: --light-allocation per-light does not apply to it"
                );
            }
        } else if ris.any() {
            bail!("--ris-candidates and --ris-source apply to --strategy ris");
        }
        if let Some(n) = self.light_samples {
            settings.light_samples = n;
        }
        if let Some(n) = self.bsdf_samples {
            settings.bsdf_samples = n;
        }
        if let Some(allocation) = self.light_allocation {
            settings.allocation = match allocation {
                AllocationName::PerLight => LightAllocation::PerLight,
                AllocationName::Total => LightAllocation::Total,
            };
        }
        if let Some(pick) = self.pick() {
            settings.pick = pick;
        }
        settings.heuristic = match (self.mis_heuristic, self.mis_beta) {
            (Some(HeuristicName::Balance), Some(_)) => bail!(
                "--mis-beta is the exponent of the power heuristic: \
                 it does not apply to --mis-heuristic balance"
            ),
            (Some(HeuristicName::Balance), None) => Heuristic::BALANCE,
            (_, Some(beta)) => {
                Heuristic::power(beta).map_err(|e| anyhow::anyhow!("--mis-beta: {e}"))?
            }
            (Some(HeuristicName::Power), None) => Heuristic::POWER,
            (None, None) => settings.heuristic,
        };
        Ok(())
    }

    /// The `--light-pick` distribution, if given.
    fn pick(&self) -> Option<LightPick> {
        self.light_pick.map(|pick| match pick {
            PickName::Uniform => LightPick::Uniform,
            PickName::Power => LightPick::Power,
            PickName::Area => LightPick::Area,
            PickName::Bvh => LightPick::Bvh,
        })
    }

    /// Whether any direct-lighting-only knob was given.
    fn any(&self) -> bool {
        self.strategy.is_some()
            || self.light_samples.is_some()
            || self.bsdf_samples.is_some()
            || self.light_allocation.is_some()
            || self.mis_heuristic.is_some()
            || self.mis_beta.is_some()
    }
}

/// `--integrator`: every [`IntegratorKind`] by name, with its summary in the help.
fn integrator_parser() -> impl TypedValueParser<Value = IntegratorKind> {
    let names = IntegratorKind::ALL.map(|k| PossibleValue::new(k.name()).help(k.summary()));
    PossibleValuesParser::new(names).try_map(|name| IntegratorKind::parse(&name))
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
    }
    let requested = match &args.spp_range {
        Some(range) => range.clone(),
        None if scene.spp == 0 => bail!("--spp must be at least 1"),
        None => 0..scene.spp,
    };
    if let Some(kind) = args.integrator {
        scene.integrator.kind = kind;
    }
    if let Some(sampler) = args.sampler {
        scene.sampler = sampler;
    }
    if args.direct.strategy.is_some() && args.integrator.is_none() {
        scene.integrator.kind = IntegratorKind::Direct;
    }
    if let Some(depth) = args.max_depth {
        scene.integrator.max_depth = depth;
    }
    let time_limit = crate::workers::time_budget(args.time)?;
    if matches!(scene.film.filter, FilterDescription::Gaussian { .. }) {
        eprintln!(
            "mcrender: warning: {}: the gaussian reconstruction filter is not supported; \
             rendering with a box filter",
            scene.source
        );
    }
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
    let mut integrator = Integrator::new(&scene.integrator)
        .map_err(|e| anyhow::anyhow!("{}: integrator: {e}", scene.source))?;
    match &mut integrator {
        Integrator::Direct(settings) => {
            if args.path.any() {
                bail!("--nee, --bounce and --nee-sampling apply to --integrator path");
            }
            args.direct.apply(settings, &args.ris)?;
            check_sample_counts(settings, world.lights().len(), &args.direct, &scene.source)?;
            if let Some(warning) = settings
                .applicability(&world)
                .map_err(|e| anyhow::anyhow!("{}: {e}", scene.source))?
            {
                eprintln!("mcrender: warning: {warning}");
            }
        }
        Integrator::Path(settings) => {
            if args.direct.any() {
                bail!(
                    "--strategy and the other direct-lighting options apply to --integrator direct"
                );
            }
            args.path.apply(settings, args.direct.pick(), &args.ris)?;
        }
        _ if args.direct.any() || args.path.any() || args.ris.any() => {
            bail!("the sampling options apply to --integrator direct or path")
        }
        _ => {}
    }

    let (width, height) = (scene.film.width, scene.film.height);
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
    let bar = progress_bar(requested.len() as u64);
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
            bar.set_position((next - requested.start + p.spp_done) as u64);
            bar.set_message(format!(
                "{:.1} Msamples/s",
                samples / p.elapsed.as_secs_f64() / 1e6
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
    };
    write_film_images(&outcome.film, &output, args.variance.as_deref(), &options)?;
    header.samples = SampleSet::from_range(requested.start..end);
    if let Some(path) = checkpoint {
        write_state(path, &header, &outcome.film)?;
    }
    let render_seconds = outcome.elapsed.as_secs_f64();
    let samples = outcome.spp_done as u64 * width as u64 * height as u64;
    if let Some(path) = &args.stats {
        let stats = serde_json::json!({
            "scene": scene.source,
            "output": output.display().to_string(),
            "width": width,
            "height": height,
            "spp": spp_held,
            "spp_requested": requested.len(),
            "spp_this_run": outcome.spp_done,
            "samples_held": header.samples.to_string(),
            "seed": args.seed,
            "sampler": scene.sampler.name(),
            "threads": pool.current_num_threads(),
            "integrator": format!("{:?}", integrator),
            "accel": accel.name(),
            "seconds": { "load": load_seconds, "bvh_build": build_seconds, "render": render_seconds },
            "primitives": world.primitive_count(),
            "degenerate_triangles_skipped": loaded.degenerate_triangles,
            "rays": outcome.rays,
            "mrays_per_second": outcome.rays as f64 / render_seconds / 1e6,
            "samples": samples,
            "msamples_per_second": samples as f64 / render_seconds / 1e6,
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
    eprintln!(
        "mcrender: {} spp in {:.2} s ({:.1} Msamples/s) → {}{saved}",
        outcome.spp_done,
        render_seconds,
        samples as f64 / render_seconds / 1e6,
        output.display()
    );
    Ok(ExitCode::SUCCESS)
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

/// A sample count of one technique: 0 to [`MAX_TECHNIQUE_SAMPLES`].
fn technique_samples(text: &str) -> Result<u32, String> {
    match text.trim().parse::<u64>() {
        Ok(n) if n <= u64::from(MAX_TECHNIQUE_SAMPLES) => Ok(n as u32),
        Ok(n) => Err(format!(
            "{n} is more than the {MAX_TECHNIQUE_SAMPLES} samples per shading point allowed"
        )),
        Err(_) => Err(format!("expected a number of samples, got `{text}`")),
    }
}

/// Refuses direct-lighting sample counts (from the command line or, named
/// by `source`, from the scene) over [`MAX_TECHNIQUE_SAMPLES`] per shading
/// point — with `per-light`, N for each of the `lights` lights.
fn check_sample_counts(
    settings: &DirectSettings,
    lights: usize,
    args: &DirectArgs,
    source: &str,
) -> Result<()> {
    let limit = MAX_TECHNIQUE_SAMPLES;
    let per_point = settings.light_samples_per_point(lights);
    if per_point > limit {
        let what = match args.light_samples {
            Some(_) => "--light-samples".to_owned(),
            None => format!("{source}: emitter_samples"),
        };
        let each = match settings.allocation {
            LightAllocation::PerLight if settings.strategy != Strategy::Ris => format!(
                " ({} for each of {lights} lights with --light-allocation per-light)",
                settings.light_samples
            ),
            _ => String::new(),
        };
        bail!(
            "{what}: {per_point} light samples per shading point{each}, more than the {limit} allowed"
        );
    }
    if settings.bsdf_samples > limit {
        let what = match args.bsdf_samples {
            Some(_) => "--bsdf-samples".to_owned(),
            None => format!("{source}: bsdf_samples"),
        };
        bail!(
            "{what}: {} direction samples per shading point, more than the {limit} allowed",
            settings.bsdf_samples
        );
    }
    Ok(())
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

/// A progress bar with ETA and throughput on a terminal; hidden otherwise.
fn progress_bar(spp: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(spp), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} spp  {elapsed} (ETA {eta})  {msg}")
            .expect("the template is valid"),
    );
    bar
}
