//! The options that choose *what* a render computes (`RenderOptions`): the
//! integrator, the sampler, the depth and every estimator knob of the direct
//! integrator and the path tracer. `render` flattens them into its command
//! line; `compare --variant NAME='OPTIONS'` and other front ends (the Python
//! package) parse a token list with the same parser
//! ([`RenderOptions::parse_tokens`]), so an option means one thing and fails
//! with one message wherever it is given.
//!
//! Applying them is two steps: [`RenderOptions::configure`] sets what the
//! scene description holds (integrator kind, sampler, depth), and
//! [`RenderOptions::integrator`] builds the integrator of the configured
//! scene with the estimator knobs applied.

use anyhow::{Result, bail};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, ValueEnum};
use render::integrator::{
    AoSettings, DirectSettings, DirectionSampler, Integrator, LightAllocation, PathSettings,
    RisSettings, RisSource, Strategy,
};
use render::light::LightSampling;
use render::limits::MAX_TECHNIQUE_SAMPLES;
use render::scene::{IntegratorKind, SceneDescription};
use render::world::{LightPick, World};
use sampling::SamplerKind;
use sampling::mis::Heuristic;

/// What a render computes: integrator, sampler, depth and estimator knobs.
/// Every field is `None` when not given: the scene file's value stands.
#[derive(Args, Clone, Debug, Default, PartialEq)]
pub struct RenderOptions {
    /// Integrator, overriding the scene's.
    #[arg(long, value_parser = integrator_parser())]
    pub integrator: Option<IntegratorKind>,
    /// Sampler: independent, stratified or sobol (default: the scene's, else independent).
    #[arg(long, value_parser = SamplerKind::parse)]
    pub sampler: Option<SamplerKind>,
    /// Maximum path segments (Mitsuba's max_depth: 1 emitters, 2 direct, −1 unbounded).
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(i32).range(-1..))]
    pub max_depth: Option<i32>,
    /// The direct integrator's knobs.
    #[command(flatten)]
    pub direct: DirectOptions,
    /// The path tracer's knobs.
    #[command(flatten)]
    pub path: PathOptions,
    /// The candidates of resampled importance sampling.
    #[command(flatten)]
    pub ris: RisOptions,
    /// Ambient occlusion's knobs.
    #[command(flatten)]
    pub ao: AoOptions,
}

/// The knobs of the direct-lighting estimators (`--integrator direct`).
#[derive(Args, Clone, Debug, Default, PartialEq)]
pub struct DirectOptions {
    /// Direct-lighting estimator (implies `--integrator direct`).
    #[arg(long, value_parser = Strategy::parse)]
    pub strategy: Option<Strategy>,
    /// Light samples per shading point (per light with `--light-allocation
    /// per-light`), at most 65536 in all.
    #[arg(long, value_name = "N", value_parser = technique_samples)]
    pub light_samples: Option<u32>,
    /// Direction samples per shading point (BSDF, hemisphere, cosine, θ/φ;
    /// the BSDF half of `mis`), at most 65536.
    #[arg(long, value_name = "N", value_parser = technique_samples)]
    pub bsdf_samples: Option<u32>,
    /// Spread light samples over every light, or draw N lights in total.
    #[arg(long, value_enum)]
    pub light_allocation: Option<AllocationName>,
    /// Distribution that picks lights with `--light-allocation total`.
    #[arg(long, value_enum)]
    pub light_pick: Option<PickName>,
    /// MIS heuristic (default: power, β = 2).
    #[arg(long, value_enum)]
    pub mis_heuristic: Option<HeuristicName>,
    /// Exponent β > 0 of the power heuristic (default 2). Given alone it
    /// selects the power heuristic; with `--mis-heuristic balance` (which has
    /// no exponent) it is refused.
    #[arg(long, value_name = "B")]
    pub mis_beta: Option<f32>,
}

/// The teaching knobs of the path tracer (`--integrator path`).
#[derive(Args, Clone, Debug, Default, PartialEq)]
pub struct PathOptions {
    /// Next-event estimation at every vertex (off: pure BSDF sampling, emission on hit).
    #[arg(long, value_enum)]
    pub nee: Option<Switch>,
    /// How bounce directions are drawn.
    #[arg(long, value_enum)]
    pub bounce: Option<BounceName>,
    /// How next-event estimation samples a light.
    #[arg(long, value_enum)]
    pub nee_sampling: Option<NeeSamplingName>,
}

/// The knobs of ambient occlusion (`--integrator ao`).
#[derive(Args, Clone, Debug, Default, PartialEq)]
pub struct AoOptions {
    /// How ambient occlusion draws directions: uniform-hemisphere, theta-phi
    /// or cosine (default: the scene's, else cosine).
    #[arg(long, value_name = "S", value_parser = AoSettings::parse_sampler)]
    pub ao_sampling: Option<DirectionSampler>,
    /// Occluders farther than D do not count (default: the scene's
    /// `ray_length`, else any distance).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub ao_distance: Option<f32>,
    /// Ambient-occlusion directions per shading point (default 1).
    #[arg(long, value_name = "N")]
    pub ao_samples: Option<u32>,
}

impl AoOptions {
    /// Apply the knobs to the settings, checking the result.
    fn apply(&self, settings: &mut AoSettings) -> Result<()> {
        if let Some(sampler) = self.ao_sampling {
            settings.sampler = sampler;
        }
        if let Some(distance) = self.ao_distance {
            settings.distance = distance;
        }
        if let Some(samples) = self.ao_samples {
            settings.samples = samples;
        }
        settings
            .check()
            .map_err(|e| anyhow::anyhow!("--integrator ao: {e}"))
    }

    /// Whether any ambient-occlusion knob was given.
    fn any(&self) -> bool {
        self.ao_sampling.is_some() || self.ao_distance.is_some() || self.ao_samples.is_some()
    }
}

/// `on` / `off`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Switch {
    /// Enabled.
    On,
    /// Disabled.
    Off,
}

/// `--bounce` values.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum BounceName {
    /// Uniform on the hemisphere.
    Uniform,
    /// ∝ cos θ.
    Cosine,
    /// The material's sampling.
    Bsdf,
}

/// `--nee-sampling` values.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum NeeSamplingName {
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
#[derive(Args, Clone, Debug, Default, PartialEq)]
pub struct RisOptions {
    /// Candidates per resampled sample (default 4), at most 65536
    /// (`render::limits::MAX_TECHNIQUE_SAMPLES`).
    #[arg(
        long,
        value_name = "M",
        value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_TECHNIQUE_SAMPLES))
    )]
    pub ris_candidates: Option<u32>,
    /// Where the candidates come from: light sampling (default), or mis,
    /// light and BSDF sampling in turn.
    #[arg(long, value_parser = RisSource::parse)]
    pub ris_source: Option<RisSource>,
}

impl RisOptions {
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

/// `--light-allocation` values.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum AllocationName {
    /// N samples of every light.
    PerLight,
    /// N samples in total.
    Total,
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

/// Refuses light samples (`--light-samples`, or the scene's
/// `emitter_samples` named by `source`; every light's with per-light
/// allocation) or direction samples over [`MAX_TECHNIQUE_SAMPLES`] per
/// shading point.
fn check_sample_counts(
    settings: &DirectSettings,
    lights: usize,
    options: &DirectOptions,
    source: &str,
) -> Result<()> {
    let limit = MAX_TECHNIQUE_SAMPLES;
    let per_point = settings.light_samples_per_point(lights);
    if per_point > limit {
        let what = match options.light_samples {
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
        let what = match options.bsdf_samples {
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

/// `--light-pick` values.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum PickName {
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
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum HeuristicName {
    /// (n p)^β / Σ (n p)^β, β from `--mis-beta` (default 2).
    Power,
    /// n p / Σ n p.
    Balance,
}

/// A token list parsed as the options alone (no command name).
#[derive(Parser)]
#[command(no_binary_name = true, disable_help_flag = true)]
struct Tokens {
    #[command(flatten)]
    options: RenderOptions,
}

impl RenderOptions {
    /// The options of `tokens` (e.g. `["--strategy", "mis", "--light-samples",
    /// "4"]`), parsed by the command line's own parser; an error is one line,
    /// the command line's message.
    pub fn parse_tokens(tokens: &[&str]) -> Result<Self> {
        Tokens::try_parse_from(tokens)
            .map(|t| t.options)
            .map_err(|e| anyhow::anyhow!(crate::clap_error_line(&e)))
    }

    /// Sets in `scene` what the options choose there: the integrator
    /// (`--integrator`, or `direct` when only `--strategy` is given), the
    /// sampler and the maximum depth.
    pub fn configure(&self, scene: &mut SceneDescription) -> Result<()> {
        if let Some(kind) = self.integrator {
            scene.integrator.kind = kind;
        } else if self.direct.strategy.is_some() {
            scene.integrator.kind = IntegratorKind::Direct;
        }
        if let Some(sampler) = self.sampler {
            scene.sampler = sampler;
        }
        if let Some(depth) = self.max_depth {
            scene.integrator.max_depth = depth;
        }
        Ok(())
    }

    /// The integrator of `scene` (configured by [`Self::configure`]) with
    /// the estimator options applied; fails on an option its integrator does
    /// not read, and warns on stderr when the estimator cannot see some of
    /// `world`'s lights.
    pub fn integrator(&self, scene: &SceneDescription, world: &World) -> Result<Integrator> {
        let mut integrator = Integrator::new(&scene.integrator)
            .map_err(|e| anyhow::anyhow!("{}: integrator: {e}", scene.source))?;
        if self.ao.any() && !matches!(integrator, Integrator::Ao(_)) {
            bail!("--ao-sampling, --ao-distance and --ao-samples apply to --integrator ao");
        }
        match &mut integrator {
            Integrator::Ao(settings) => {
                if self.direct.any() || self.direct.light_pick.is_some() || self.path.any() {
                    bail!("the light and path sampling options do not apply to --integrator ao");
                }
                self.ao.apply(settings)?;
            }
            Integrator::Direct(settings) => {
                if self.path.any() {
                    bail!("--nee, --bounce and --nee-sampling apply to --integrator path");
                }
                self.direct.apply(settings, &self.ris)?;
                self.direct.check_used(settings)?;
                check_sample_counts(settings, world.lights().len(), &self.direct, &scene.source)?;
                if let Some(warning) = settings
                    .applicability(world)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", scene.source))?
                {
                    eprintln!("mcrender: warning: {warning}");
                }
            }
            Integrator::Path(settings) => {
                if self.direct.any() {
                    bail!(
                        "--strategy and the other direct-lighting options apply to --integrator direct"
                    );
                }
                self.path.apply(settings, self.direct.pick(), &self.ris)?;
                if !settings.nee {
                    for (flag, given) in [
                        ("--light-pick", self.direct.light_pick.is_some()),
                        ("--nee-sampling", self.path.nee_sampling.is_some()),
                    ] {
                        if given {
                            bail!(
                                "{flag} chooses how next-event estimation samples lights: it does not apply with --nee off"
                            );
                        }
                    }
                }
            }
            _ if self.direct.any()
                || self.direct.light_pick.is_some()
                || self.path.any()
                || self.ris.any() =>
            {
                bail!("the sampling options apply to --integrator direct or path")
            }
            _ => {}
        }
        Ok(integrator)
    }
}

impl PathOptions {
    /// Apply the command-line knobs (and `--light-pick`, and the candidates
    /// of `--nee-sampling ris`) to the path settings.
    fn apply(
        &self,
        settings: &mut PathSettings,
        pick: Option<LightPick>,
        ris: &RisOptions,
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

impl DirectOptions {
    /// Apply the command-line knobs (and the candidates of `ris`) to the
    /// scene's direct settings.
    fn apply(&self, settings: &mut DirectSettings, ris: &RisOptions) -> Result<()> {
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

    /// Fails on an option that `settings` (with the options applied) does
    /// not read: light options with a strategy that samples no light,
    /// `--bsdf-samples` with one that samples no direction, `--light-pick`
    /// with `per-light`, the MIS options without `mis`. A flag that changes
    /// nothing would make a comparison of two identical images.
    fn check_used(&self, settings: &DirectSettings) -> Result<()> {
        let strategy = settings.strategy.name();
        let lights = settings.strategy.samples_lights();
        let directions =
            settings.strategy == Strategy::Mis || settings.strategy.direction_sampler().is_some();
        let unused = [
            ("--light-samples", self.light_samples.is_some() && !lights),
            (
                "--light-allocation",
                self.light_allocation.is_some() && !lights,
            ),
            ("--light-pick", self.light_pick.is_some() && !lights),
            ("--bsdf-samples", self.bsdf_samples.is_some() && !directions),
        ];
        if let Some((flag, _)) = unused.iter().find(|(_, unused)| *unused) {
            let what = if lights { "no direction" } else { "no light" };
            bail!("{flag} does not apply to --strategy {strategy}, which samples {what}");
        }
        if self.light_pick.is_some() && settings.allocation == LightAllocation::PerLight {
            bail!(
                "--light-pick does not apply to --light-allocation per-light, which samples \
                 every light (the pick chooses lights with --light-allocation total)"
            );
        }
        if settings.strategy != Strategy::Mis {
            for (flag, given) in [
                ("--mis-heuristic", self.mis_heuristic.is_some()),
                ("--mis-beta", self.mis_beta.is_some()),
            ] {
                if given {
                    bail!(
                        "{flag} weighs the techniques of --strategy mis: it does not apply to --strategy {strategy}"
                    );
                }
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_parse_as_the_command_line() {
        let options = RenderOptions::parse_tokens(&["--strategy", "mis", "--light-samples", "4"])
            .expect("valid options");
        assert_eq!(options.direct.strategy, Some(Strategy::Mis));
        assert_eq!(options.direct.light_samples, Some(4));
        assert_eq!(
            RenderOptions::parse_tokens(&[]).unwrap(),
            RenderOptions::default()
        );
        let error = RenderOptions::parse_tokens(&["--strategy", "nope"]).unwrap_err();
        let line = crate::one_line(&error);
        assert!(!line.contains('\n') && line.contains("nope"), "{line}");
        assert!(RenderOptions::parse_tokens(&["--spp", "4"]).is_err());
    }
}
