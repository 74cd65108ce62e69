//! A lab run: its options (`LabArgs`), the scene built for the direct
//! integrator (`LabScene`), what it compares (`Technique`), and the session
//! that renders each technique against one reference (`Session`).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Result, bail};
use clap::Args;
use render::integrator::{Integrator, Strategy};
use render::scene::IntegratorKind;
use render::world::World;
use sampling::SamplerKind;

use super::budget::Budget;
use super::progressive::{Progressive, render_progressive};
use super::reference::{Reference, reference};
use crate::output::create_output_dir;
use crate::scene_args::SceneArgs;
use crate::workers::{cancel_flag, thread_pool};

/// The options of the lab commands that render (`compare`, `convergence`):
/// the reference, where the files go, the seed and the worker threads.
#[derive(Args, Debug)]
pub struct LabArgs {
    /// Reference image (.exr, .pfm, .hdr, .png) of the same size. Without one,
    /// `mis` is rendered at 16× the budget with an independent seed.
    #[arg(long, value_name = "FILE")]
    reference: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seed of every random stream (the same for every strategy).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    threads: Option<usize>,
}

impl LabArgs {
    /// Creates the output directory, loads `scene` and gets the reference:
    /// what every strategy is then rendered and measured with, within the
    /// budget of `spp` and `time` (see [`Budget::from_options`]).
    pub fn start(&self, scene: &SceneArgs, spp: Option<u32>, time: Option<f64>) -> Result<Session> {
        create_output_dir(&self.out)?;
        let scene = LabScene::load(scene, self.threads)?;
        let budget = Budget::from_options(spp, time, scene.spp)?;
        let cancel = cancel_flag()?;
        let reference = reference(
            &scene,
            self.reference.as_deref(),
            budget,
            self.seed,
            &cancel,
        )?;
        Ok(Session {
            scene,
            budget,
            reference,
            seed: self.seed,
            cancel,
        })
    }
}

/// What the lab renders and compares: a strategy with a sampler, under a name
/// (the strategy's, or `strategy+sampler` when samplers are compared).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Technique {
    /// The direct-lighting strategy.
    pub strategy: Strategy,
    /// Where its numbers come from.
    pub sampler: SamplerKind,
    /// The name in tables, plots and file names.
    pub name: String,
}

impl Technique {
    /// `strategy` with `sampler`, named after the strategy alone, or after
    /// both when `show_sampler`.
    pub fn new(strategy: Strategy, sampler: SamplerKind, show_sampler: bool) -> Self {
        let name = if show_sampler {
            format!("{}+{}", strategy.name(), sampler.name())
        } else {
            strategy.name().to_owned()
        };
        Self {
            strategy,
            sampler,
            name,
        }
    }

    /// Every strategy of `strategies` with every sampler of `samplers` (the
    /// independent one when empty), samplers named when any is given.
    pub fn product(strategies: &[Strategy], samplers: &[SamplerKind]) -> Vec<Self> {
        let show = !samplers.is_empty();
        let samplers = if show {
            samplers
        } else {
            &[SamplerKind::Independent]
        };
        strategies
            .iter()
            .flat_map(|&s| samplers.iter().map(move |&k| Self::new(s, k, show)))
            .collect()
    }
}

/// A loaded scene, its budget and reference: renders of strategies to compare.
pub struct Session {
    /// The scene.
    pub scene: LabScene,
    /// The budget of every render.
    pub budget: Budget,
    /// What every render is measured against.
    pub reference: Reference,
    /// The seed of every render.
    seed: u64,
    /// Set by SIGINT/SIGTERM.
    cancel: Arc<AtomicBool>,
}

impl Session {
    /// Renders `technique` within the budget, measured against the reference
    /// at every snapshot (warning first if it cannot see the point lights;
    /// an error if it cannot estimate the scene at all).
    pub fn render(&self, technique: &Technique) -> Result<Progressive> {
        self.scene.check(technique.strategy)?;
        render_progressive(
            &self.scene,
            technique,
            self.seed,
            self.budget,
            Some(&self.reference.image),
            &self.cancel,
        )
    }
}

/// A scene ready for the direct integrator.
pub struct LabScene {
    /// Where it came from (the file, or the built-in Cornell box), for reports.
    pub source: String,
    /// The built world.
    pub world: World,
    /// The direct integrator with the scene's settings (its strategy is replaced per render).
    pub integrator: Integrator,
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
        let pool = thread_pool(threads)?;
        let mut scene = args.load()?.scene;
        scene.integrator.kind = IntegratorKind::Direct;
        let world = pool.install(|| World::build(&scene))?;
        let integrator = Integrator::new(&scene.integrator)
            .map_err(|e| anyhow::anyhow!("{}: integrator: {e}", scene.source))?;
        Ok(Self {
            source: scene.source.to_string(),
            world,
            integrator,
            width: scene.film.width,
            height: scene.film.height,
            spp: scene.spp,
            pool,
        })
    }

    /// The direct integrator with `strategy`.
    pub fn integrator(&self, strategy: Strategy) -> Integrator {
        let mut integrator = self.integrator;
        if let Integrator::Direct(settings) = &mut integrator {
            settings.strategy = strategy;
        }
        integrator
    }

    /// Whether `strategy` can estimate the scene
    /// ([`render::integrator::DirectSettings::applicability`]): an error, or
    /// a warning on stderr.
    pub fn check(&self, strategy: Strategy) -> Result<()> {
        if let Integrator::Direct(settings) = self.integrator(strategy) {
            match settings.applicability(&self.world) {
                Err(e) => bail!("{}: {e}", self.source),
                Ok(Some(warning)) => eprintln!("mcrender: warning: {warning}"),
                Ok(None) => {}
            }
        }
        Ok(())
    }
}
