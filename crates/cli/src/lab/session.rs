//! A lab run: its options (`LabArgs`), the scene built once (`LabScene`),
//! each variant made ready to render (`Prepared`: its integrator and sampler,
//! from `render`'s own option code), and the session that renders every
//! variant, once per seed, against one reference in every region (`Session`).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Result, bail};
use clap::Args;
use render::integrator::Integrator;
use render::scene::SceneDescription;
use render::world::World;
use sampling::SamplerKind;

use super::budget::Budget;
use super::progress;
use super::progressive::{Measured, Progressive, render_progressive};
use super::reference::{Given, Reference, reference};
use super::regions::{RegionArg, Regions};
use super::variant::Variant;
use crate::output::create_output_dir;
use crate::scene_args::SceneArgs;
use crate::workers::{cancel_flag, thread_pool};

/// The options of the lab commands that render (`compare`, `convergence`):
/// the reference, the regions measured, the runs, where the files go, the
/// seed and the worker threads.
#[derive(Args, Debug)]
pub struct LabArgs {
    /// Reference image (.exr, .pfm, .hdr, .png) of the same size. Without one,
    /// the lab renders one (direct variants: `mis`; path: `path`; ao: cosine)
    /// at 16× the budget with an independent seed.
    #[arg(long, value_name = "FILE")]
    reference: Option<PathBuf>,
    /// Samples per pixel of the reference the lab renders (default: 16× the
    /// budget's spp, or 16× its time).
    #[arg(long, value_name = "N", conflicts_with = "reference")]
    reference_spp: Option<u32>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seed of every random stream (the same for every variant); with
    /// `--seeds K`, the first of K consecutive seeds.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// Render every variant K times (seeds S, S+1, …) and report each
    /// figure as a mean with its 95 % confidence interval.
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub seeds: u32,
    /// Also measure the pixels x0 ≤ x < x1, y0 ≤ y < y1 (row 0 at the top)
    /// as a block of their own, named NAME (repeatable).
    #[arg(long, value_name = "[NAME=]x0,y0,x1,y1", value_parser = RegionArg::parse)]
    region: Vec<RegionArg>,
    /// Also measure the pixels where this PNG (of the film's size) is above ½.
    #[arg(long, value_name = "FILE.png")]
    mask: Option<PathBuf>,
    /// Leave out of every measurement the pixels that see a light directly
    /// (an emitter or the environment).
    #[arg(long)]
    exclude_emitters: bool,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    threads: Option<usize>,
}

impl LabArgs {
    /// Creates the output directory, loads `scene`, prepares `variants`,
    /// builds the regions and gets the reference: what every variant is
    /// then rendered and measured with, within the budget of `spp` and
    /// `time` (see [`Budget::from_options`]).
    pub fn start(
        &self,
        scene: &SceneArgs,
        variants: &[Variant],
        spp: Option<u32>,
        time: Option<f64>,
    ) -> Result<(Session, Vec<Prepared>)> {
        if self.reference_spp == Some(0) {
            bail!("--reference-spp must be at least 1");
        }
        create_output_dir(&self.out)?;
        let scene = LabScene::load(scene, self.threads)?;
        let budget = Budget::from_options(spp, time, scene.spp)?;
        let regions = Regions::build(
            &self.region,
            self.mask.as_deref(),
            self.exclude_emitters,
            &scene.world,
            (scene.width, scene.height),
        )?;
        Session::start(
            scene,
            variants,
            budget,
            self.reference.as_deref().map(Given::File),
            self.reference_spp,
            self.seed,
            self.seeds,
            regions,
            cancel_flag()?,
        )
    }
}

/// A variant ready to render: the integrator and sampler its options give
/// with the scene's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Prepared {
    /// The variant's name.
    pub name: String,
    /// Its options as given.
    pub spec: String,
    /// The integrator.
    pub integrator: Integrator,
    /// Where its numbers come from.
    pub sampler: SamplerKind,
}

/// The session's renders of one variant: one per seed, the first seed's first.
pub struct Runs {
    /// The variant.
    pub variant: Prepared,
    /// One render per seed.
    pub runs: Vec<Progressive>,
}

/// A loaded scene, its budget, reference and regions: renders of variants
/// to compare.
pub struct Session {
    /// The scene.
    pub scene: LabScene,
    /// The budget of every render.
    pub budget: Budget,
    /// What every render is measured against.
    pub reference: Reference,
    /// Where every render is measured.
    pub regions: Regions,
    /// The seeds of the runs of each variant.
    pub seeds: Vec<u64>,
    /// Set by SIGINT/SIGTERM.
    cancel: Arc<AtomicBool>,
}

impl Session {
    /// Prepares `variants` in `scene` and gets the reference (`given`, or
    /// rendered at `budget.reference(reference_spp)`): the session of `seeds`
    /// runs per variant from `seed` on, measured in `regions`, stopped by
    /// `cancel`.
    #[allow(clippy::too_many_arguments)]
    pub fn start(
        scene: LabScene,
        variants: &[Variant],
        budget: Budget,
        given: Option<Given>,
        reference_spp: Option<u32>,
        seed: u64,
        seeds: u32,
        regions: Regions,
        cancel: Arc<AtomicBool>,
    ) -> Result<(Self, Vec<Prepared>)> {
        let prepared = variants
            .iter()
            .map(|v| scene.prepare(v))
            .collect::<Result<Vec<_>>>()?;
        let reference = reference(
            &scene,
            given,
            &prepared,
            budget.reference(reference_spp),
            seed,
            &regions,
            &cancel,
        )?;
        let seeds = (0..u64::from(seeds))
            .map(|k| seed.wrapping_add(k))
            .collect();
        Ok((
            Self {
                scene,
                budget,
                reference,
                regions,
                seeds,
                cancel,
            },
            prepared,
        ))
    }

    /// Renders `variant` once per seed within the budget, measured against
    /// the reference in every region at every snapshot, with a progress bar
    /// on a terminal.
    pub fn render(&self, variant: &Prepared) -> Result<Runs> {
        let measured = Measured {
            reference: &self.reference.image,
            regions: &self.regions,
        };
        let mut runs = Vec::with_capacity(self.seeds.len());
        for (k, &seed) in self.seeds.iter().enumerate() {
            let label = if self.seeds.len() > 1 {
                format!("{} (seed {}/{})", variant.name, k + 1, self.seeds.len())
            } else {
                variant.name.clone()
            };
            let bar = progress::bar(&label, self.budget);
            let run = render_progressive(
                &self.scene,
                variant,
                seed,
                self.budget,
                Some(&measured),
                &self.cancel,
                &bar,
            );
            bar.finish_and_clear();
            runs.push(run?);
        }
        Ok(Runs {
            variant: variant.clone(),
            runs,
        })
    }
}

/// A scene built once for every variant.
pub struct LabScene {
    /// Where it came from (the file, or the built-in Cornell box), for reports.
    pub source: String,
    /// The built world.
    pub world: World,
    /// The scene's settings (integrator, sampler, film) without its
    /// geometry, which the world holds: what each variant's options change.
    settings: SceneDescription,
    /// Film width.
    pub width: u32,
    /// Film height.
    pub height: u32,
    /// The scene's samples per pixel.
    pub spp: u32,
    /// The worker threads.
    pub pool: rayon::ThreadPool,
}

impl LabScene {
    /// Load `args`' scene and build it with `threads` workers (all cores when `None`).
    pub fn load(args: &SceneArgs, threads: Option<usize>) -> Result<Self> {
        Self::build(args.load()?.scene, threads)
    }

    /// Build `scene` with `threads` workers (all cores when `None`).
    pub fn build(mut scene: SceneDescription, threads: Option<usize>) -> Result<Self> {
        let pool = thread_pool(threads)?;
        let world = pool.install(|| World::build(&scene))?;
        scene.shapes.clear();
        scene.materials.clear();
        scene.emitters.clear();
        Ok(Self {
            source: scene.source.clone(),
            world,
            width: scene.film.image_size().0,
            height: scene.film.image_size().1,
            spp: scene.spp,
            settings: scene,
            pool,
        })
    }

    /// `variant`'s integrator and sampler: its options applied to the
    /// scene's settings as `render` applies them.
    pub fn prepare(&self, variant: &Variant) -> Result<Prepared> {
        let mut settings = self.settings.clone();
        let fail =
            |e: anyhow::Error| anyhow::anyhow!("variant {}: {}", variant.name, crate::one_line(&e));
        variant.options.configure(&mut settings).map_err(fail)?;
        let integrator = variant
            .options
            .integrator(&settings, &self.world)
            .map_err(fail)?;
        Ok(Prepared {
            name: variant.name.clone(),
            spec: variant.spec.clone(),
            integrator,
            sampler: settings.sampler,
        })
    }
}
