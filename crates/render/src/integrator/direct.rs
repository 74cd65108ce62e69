//! Direct lighting with every estimator of the lecture, selectable
//! (DESIGN.md §1.2; the strategies and their costs are in docs/strategies.md).
//!
//! At the first surface the camera sees, the reflected direct light
//! `Lr = ∫ Le fr |cos θ| dω` is estimated by one of:
//!
//! - direction sampling — `uniform-hemisphere`, `theta-phi` (the naive regular
//!   map with its true pdf 1/(π² sin θ)), `cosine`, `bsdf` — where a ray must
//!   hit an emitter to count: `f Le |cos θ| / p(ω)`;
//! - light sampling — `light-area` (uniform points q, then
//!   p_ω = p_A ‖p − q‖² / |cos θq|) or `light-solid-angle` (cone of a sphere,
//!   spherical triangle or rectangle; area where unavailable): a shadow ray
//!   decides visibility;
//! - `mis`: both, weighted by the power (β, default 2) or balance heuristic
//!   with the sample counts (Veach & Guibas 1995), as Mitsuba's `direct` does.
//!
//! Several lights: `per-light` sums N samples of every light; `total` draws N
//! lights from a discrete distribution (uniform, ∝ power or ∝ area) and divides
//! by the probability of the pick. Light sample k (of all lights in turn with
//! `per-light`) and direction sample k draw from dimension block k
//! (`integrator::dimensions`). Emitters seen by the camera count as in
//! Mitsuba unless hidden.

use glam::Vec3;
use sampling::PixelSample;
use sampling::mis::{Heuristic, Technique};
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::batch::Batch;
use super::dimensions;
use super::directions::{DirectionSampler, Shading};
use super::queues::{VisibilityQueue, add_means, start_sums};
use super::ris::{Resampler, RisSettings};
use crate::geometry::Ray;
use crate::light::{LightContext, LightPoint, LightSampling};
use crate::scene::Rgb;
use crate::world::{Coherence, LightPick, SurfaceHit, World};

/// The estimators of direct lighting (the CLI names them exactly so).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Directions uniform on the hemisphere, pdf 1/(2π).
    UniformHemisphere,
    /// The regular θ, φ map with its true pdf 1/(π² sin θ).
    ThetaPhi,
    /// Directions ∝ cos θ.
    Cosine,
    /// The material's own sampling.
    Bsdf,
    /// Uniform points on the lights, with the change of domain.
    LightArea,
    /// Directions uniform in the light's solid angle.
    LightSolidAngle,
    /// Light (solid angle) and BSDF sampling combined by MIS.
    Mis,
    /// Resampled importance sampling of `Le · fr · |cos θ|` from light or
    /// light-and-BSDF candidates ([`super::ris`]).
    Ris,
}

impl Strategy {
    /// Every strategy, in the order of the lecture.
    pub const ALL: [Self; 8] = [
        Self::UniformHemisphere,
        Self::ThetaPhi,
        Self::Cosine,
        Self::Bsdf,
        Self::LightArea,
        Self::LightSolidAngle,
        Self::Mis,
        Self::Ris,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::UniformHemisphere => "uniform-hemisphere",
            Self::ThetaPhi => "theta-phi",
            Self::Cosine => "cosine",
            Self::Bsdf => "bsdf",
            Self::LightArea => "light-area",
            Self::LightSolidAngle => "light-solid-angle",
            Self::Mis => "mis",
            Self::Ris => "ris",
        }
    }

    /// The strategy called `name`, or an error listing the valid names.
    pub fn parse(name: &str) -> Result<Self, String> {
        sampling::names::parse_name(&Self::ALL, name, Self::name, "strategy")
    }

    /// The direction sampler of a direction strategy (`None` for light strategies).
    pub fn direction_sampler(self) -> Option<DirectionSampler> {
        match self {
            Self::UniformHemisphere => Some(DirectionSampler::UniformHemisphere),
            Self::ThetaPhi => Some(DirectionSampler::ThetaPhi),
            Self::Cosine => Some(DirectionSampler::Cosine),
            Self::Bsdf => Some(DirectionSampler::Bsdf),
            Self::LightArea | Self::LightSolidAngle | Self::Mis | Self::Ris => None,
        }
    }

    /// Whether the strategy samples lights, and so can see delta lights.
    pub fn samples_lights(self) -> bool {
        matches!(
            self,
            Self::LightArea | Self::LightSolidAngle | Self::Mis | Self::Ris
        )
    }
}

/// How light samples are spread over several lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightAllocation {
    /// N samples of every light, summed.
    PerLight,
    /// N samples in total, each of a light drawn from a discrete distribution.
    Total,
}

/// The knobs of the direct integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectSettings {
    /// The estimator.
    pub strategy: Strategy,
    /// Light samples per shading point (per light with `PerLight`).
    pub light_samples: u32,
    /// Direction (BSDF, hemisphere, cosine, θ/φ) samples per shading point.
    pub bsdf_samples: u32,
    /// How light samples are spread over the lights.
    pub allocation: LightAllocation,
    /// The discrete distribution that picks lights with `Total`.
    pub pick: LightPick,
    /// The MIS heuristic.
    pub heuristic: Heuristic,
    /// Whether emitters seen directly by the camera are hidden.
    pub hide_emitters: bool,
    /// The candidates of `ris` (its `light_samples` resampled samples each
    /// draw `candidates`).
    pub ris: RisSettings,
}

impl Default for DirectSettings {
    /// MIS with one light and one BSDF sample, the power heuristic, lights
    /// picked ∝ power: Mitsuba's `direct` defaults.
    fn default() -> Self {
        Self {
            strategy: Strategy::Mis,
            light_samples: 1,
            bsdf_samples: 1,
            allocation: LightAllocation::Total,
            pick: LightPick::Power,
            heuristic: Heuristic::POWER,
            hide_emitters: false,
            ris: RisSettings::default(),
        }
    }
}

/// The direct integrator's queues, kept across passes.
#[derive(Default)]
pub struct Queues {
    /// The light samples' shadow rays.
    shadows: VisibilityQueue,
    /// The direction samples that met an emitter (or nothing, under an
    /// environment), waiting for their visibility up to it.
    emitter_rays: VisibilityQueue,
    /// Per pixel, the sums of its light and of its direction samples.
    light_sums: Vec<Rgb>,
    direction_sums: Vec<Rgb>,
}

impl DirectSettings {
    /// The light samples one shading point takes among `lights` lights: N
    /// of each with `PerLight`, N with `Total` or `ris` (whose resampling
    /// spans every light: the allocation does not apply), at most
    /// `u32::MAX`. The scene loaders and the command line keep it within
    /// [`crate::limits::MAX_TECHNIQUE_SAMPLES`].
    pub fn light_samples_per_point(&self, lights: usize) -> u32 {
        match self.allocation {
            LightAllocation::PerLight if self.strategy != Strategy::Ris => u32::try_from(lights)
                .unwrap_or(u32::MAX)
                .saturating_mul(self.light_samples),
            _ => self.light_samples,
        }
    }

    /// Whether the strategy can estimate `world`'s direct light: an error
    /// where it cannot at all (`light-area` samples lights by area, and a
    /// light at infinity has none: its measure is the solid angle, which
    /// `light-solid-angle` samples), a warning where it misses lights (no
    /// direction sample can hit a point light).
    pub fn applicability(&self, world: &World) -> Result<Option<String>, String> {
        let lights = world.lights();
        if self.strategy == Strategy::LightArea
            && let Some(infinite) = lights.iter().find(|l| l.is_infinite())
        {
            return Err(format!(
                "strategy light-area samples lights by their area, and the scene's {} light \
                 at infinity has none (its measure is the solid angle): use light-solid-angle \
                 or mis",
                infinite.kind_name()
            ));
        }
        let delta = lights.iter().filter(|l| l.is_delta()).count();
        Ok((delta > 0 && !self.strategy.samples_lights()).then(|| {
            format!(
                "strategy {} cannot see the scene's {delta} delta light(s) (point, spot, \
                 directional): their light is missing from its estimate (light-area, \
                 light-solid-angle and mis see them)",
                self.strategy.name()
            )
        }))
    }
}

/// The direct-lighting estimates of a batch of camera rays (traced by the
/// caller): every pixel's light samples queue their shadow rays, and its
/// direction samples the visibility rays to the emitters they meet; each queue
/// is traced as one batch, then the unblocked contributions complete the
/// estimates — the same sums in the same order as one pixel at a time.
pub fn estimate_batch(
    settings: &DirectSettings,
    world: &World,
    batch: &mut Batch,
    queues: &mut Queues,
) {
    // Each estimate counts its camera ray.
    batch.reset_estimates(1);
    let Batch {
        pixels,
        camera_rays,
        first_hits,
        estimates,
    } = batch;
    let Queues {
        shadows,
        emitter_rays,
        light_sums,
        direction_sums,
    } = queues;
    shadows.clear();
    emitter_rays.clear();
    let light_sampling = match settings.strategy {
        Strategy::LightArea => Some(LightSampling::Area),
        Strategy::LightSolidAngle | Strategy::Mis | Strategy::Ris => {
            Some(LightSampling::SolidAngle)
        }
        _ => None,
    };
    // `ris` is MIS-combined with its BSDF samples as `mis` is.
    let mis = matches!(settings.strategy, Strategy::Mis | Strategy::Ris);
    let direction_sampler = if mis {
        Some(DirectionSampler::Bsdf)
    } else {
        settings.strategy.direction_sampler()
    };
    // Rays each pixel queues at most, per half (0: the half is off).
    let lights = world.lights().len();
    let light_per_pixel = match light_sampling {
        Some(_) if lights > 0 => settings.light_samples_per_point(lights),
        _ => 0,
    };
    let direction_per_pixel = match direction_sampler {
        Some(_) => settings.bsdf_samples,
        None => 0,
    };
    start_sums(light_per_pixel, pixels.len(), light_sums);
    start_sums(direction_per_pixel, pixels.len(), direction_sums);
    // After every `run` pixels, the halves with sums are traced into them,
    // so that a queue holds at most QUEUE_LIMIT rays (nearly always one run:
    // no flush).
    let most = light_per_pixel.max(direction_per_pixel) as usize;
    let run = (QUEUE_LIMIT / most.max(1)).max(1);
    let mut next_flush = if run < pixels.len() { run } else { usize::MAX };
    for (pixel, ((sample, ray), first)) in pixels
        .iter_mut()
        .zip(&*camera_rays)
        .zip(&*first_hits)
        .enumerate()
    {
        if pixel == next_flush {
            flush(
                shadows,
                light_per_pixel,
                light_sums,
                world,
                Coherence::Coherent,
            );
            flush(
                emitter_rays,
                direction_per_pixel,
                direction_sums,
                world,
                Coherence::Incoherent,
            );
            next_flush += run;
        }
        let estimate = &mut estimates[pixel];
        let Some(hit) = first else {
            if !settings.hide_emitters {
                estimate.radiance = world.environment_radiance(ray.direction);
            }
            continue;
        };
        // Only emitters add emission (the estimate starts at zero).
        if !settings.hide_emitters && hit.light.is_some() {
            estimate.radiance += world.emitted(hit, -ray.direction);
        }
        let vertex = Vertex {
            settings,
            world,
            hit,
            shading: Shading::new(world.material(hit), hit, -ray.direction),
            mis,
            pixel,
        };
        if settings.strategy == Strategy::Ris {
            vertex.queue_resampled(sample, shadows, &mut estimate.rays);
        } else if let Some(sampling) = light_sampling {
            vertex.queue_light_samples(
                sampling,
                light_per_pixel,
                sample,
                shadows,
                &mut estimate.rays,
            );
        }
        if let Some(sampler) = direction_sampler {
            vertex.queue_direction_samples(sampler, sample, emitter_rays, &mut estimate.rays);
        }
    }

    // Each half is the mean of its samples (none: it adds nothing); the
    // light half's first, as one pixel at a time adds them.
    shadows.trace(world, Coherence::Coherent);
    if light_per_pixel > 0 {
        add_means(
            shadows,
            light_per_pixel,
            settings.light_samples,
            estimates,
            light_sums,
        );
    }
    emitter_rays.trace(world, Coherence::Incoherent);
    if direction_per_pixel > 0 {
        let n = settings.bsdf_samples;
        add_means(
            emitter_rays,
            direction_per_pixel,
            n,
            estimates,
            direction_sums,
        );
    }
}

/// Rays a queue holds at most (or one pixel's samples, where there are
/// more) before it is traced into the pixels' sums ([`flush`]): its memory
/// is bounded whatever the sample counts ask.
const QUEUE_LIMIT: usize = 1 << 14;

/// Traces the rays of `queue`, of a half that queues `per_pixel` rays per
/// pixel, adds their unblocked contributions to the pixels' `sums` and
/// empties it — each pixel's sum still adds its contributions in the order
/// they were queued; with at most one ray per pixel (no sums) it leaves the
/// queue, which then holds at most one ray per pixel of the batch, as it is.
#[cold]
fn flush(
    queue: &mut VisibilityQueue,
    per_pixel: u32,
    sums: &mut [Rgb],
    world: &World,
    coherence: Coherence,
) {
    if per_pixel > 1 {
        queue.trace(world, coherence);
        queue.add_unoccluded(sums);
        queue.clear();
    }
}

/// Everything the two halves of the estimator share at the shading point.
struct Vertex<'a> {
    settings: &'a DirectSettings,
    world: &'a World,
    hit: &'a SurfaceHit,
    shading: Shading<'a>,
    /// Whether the two halves are combined by MIS.
    mis: bool,
    /// The pixel whose estimate this is.
    pixel: usize,
}

impl Vertex<'_> {
    /// The light-sampling half: N samples per light, or N picked lights
    /// (`rounds` in all: [`DirectSettings::light_samples_per_point`]), each
    /// queued as a shadow ray with its contribution to the sum of the half.
    fn queue_light_samples(
        &self,
        sampling: LightSampling,
        rounds: u32,
        sample: &mut PixelSample,
        shadows: &mut VisibilityQueue,
        rays: &mut u32,
    ) {
        let &Self {
            settings,
            world,
            hit,
            ref shading,
            mis,
            pixel,
        } = self;
        let n = settings.light_samples;
        let ctx = hit.light_context();
        for k in 0..rounds {
            let (light, pick) = match settings.allocation {
                LightAllocation::PerLight => ((k / n) as usize, 1.0),
                LightAllocation::Total => {
                    let block = k + world.first_block();
                    match world.choose_light(settings.pick, &ctx, || {
                        dimensions::light_pick(sample, block)
                    }) {
                        Some((light, p)) => (light, p.value()),
                        None => continue,
                    }
                }
            };
            let u = dimensions::light_point(sample, k + world.first_block());
            let Some(sample) = world.lights()[light].sample(&ctx, u, sampling) else {
                continue;
            };
            if sample.radiance == Rgb::ZERO {
                continue;
            }
            let (f_cos, wi_local) = shading.eval(sample.wi);
            if f_cos == Rgb::ZERO {
                continue;
            }
            *rays += 1;
            // A delta light's sample has probability 1 (times its pick's) and
            // weight 1: no direction sample can find it.
            let (weight, divisor) = match sample.pdf {
                Density::Delta => (1.0, pick),
                Density::Continuous(pdf) => {
                    let light_pdf = Pdf::<SolidAngle>::new(pdf.value() * pick);
                    let weight = if mis {
                        let bsdf_pdf = shading.material.pdf(shading.wo, wi_local, shading.uv);
                        settings.heuristic.weight(
                            Technique::new(n as f32, light_pdf),
                            &[Technique::new(settings.bsdf_samples as f32, bsdf_pdf)],
                        )
                    } else {
                        1.0
                    };
                    (weight, light_pdf.value())
                }
            };
            // Offset afresh: one `SpawnOrigins` carried through the loops of
            // both halves cost more than it saved (docs/performance.md).
            shadows.push(
                world.shadow_ray(&mut hit.spawn_origins(), sample.wi, sample.distance),
                pixel,
                f_cos * sample.radiance * (weight / divisor),
            );
        }
    }

    /// `ris`: N resampled samples (over every light: the allocation does
    /// not apply), each queued as a shadow ray with its contribution.
    fn queue_resampled(
        &self,
        sample: &mut PixelSample,
        shadows: &mut VisibilityQueue,
        rays: &mut u32,
    ) {
        let &Self {
            settings,
            world,
            hit,
            ref shading,
            pixel,
            ..
        } = self;
        let resampler = Resampler {
            world,
            hit,
            shading,
            pick: settings.pick,
            sampling: LightSampling::SolidAngle,
        };
        let m = settings.ris.candidates;
        for k in 0..settings.light_samples {
            let block = |i| dimensions::direct_candidate(k, m, i) + world.first_block();
            let Some(kept) = resampler.sample(settings.ris, sample, block, rays) else {
                continue;
            };
            // Weighted against the BSDF samples by the power heuristic of its
            // light-sampling density, as theirs are against it (a point
            // light: 1): a deterministic partition of unity (`super::ris`).
            let weight = kept.light_pdf.map_or(1.0, |light_pdf| {
                let (_, wi_local) = shading.eval(kept.wi);
                let bsdf_pdf = shading.material.pdf(shading.wo, wi_local, shading.uv);
                settings.heuristic.weight(
                    Technique::new(settings.light_samples as f32, light_pdf),
                    &[Technique::new(settings.bsdf_samples as f32, bsdf_pdf)],
                )
            });
            *rays += 1;
            shadows.push(
                world.shadow_ray(&mut hit.spawn_origins(), kept.wi, kept.distance),
                pixel,
                kept.value * weight,
            );
        }
    }

    /// The direction-sampling half: N directions; one counts only where its
    /// ray's closest hit is an emitter (or nothing, under an environment), so
    /// each is tested against the emitters alone ([`World::emitter_hit`]) and,
    /// where it meets one, queued with its contribution for a visibility test
    /// up to that point — the closest hit without tracing the whole scene.
    fn queue_direction_samples(
        &self,
        sampler: DirectionSampler,
        sample: &mut PixelSample,
        emitter_rays: &mut VisibilityQueue,
        rays: &mut u32,
    ) {
        let &Self {
            settings,
            world,
            hit,
            ref shading,
            pixel,
            ..
        } = self;
        for k in 0..settings.bsdf_samples {
            let block = k + world.first_block();
            let u = dimensions::direction(sample, block);
            let lobe = || dimensions::lobe(sample, block);
            let Some((wi_local, pdf)) = sampler.sample(shading, lobe, u) else {
                continue;
            };
            let f_cos = shading.material.eval(shading.wo, wi_local, shading.uv) * wi_local.z.abs();
            if f_cos == Rgb::ZERO {
                continue;
            }
            let wi = shading.frame.to_world(wi_local);
            *rays += 1;
            let ray = Ray {
                origin: world.spawn_origin(hit, wi),
                direction: wi,
                t_max: f32::INFINITY,
            };
            let Some(seen) = world.emission_along(&ray) else {
                continue;
            };
            if seen.radiance == Rgb::ZERO {
                continue;
            }
            let weight = if self.mis {
                let light_pdf = light_technique_pdf(
                    settings,
                    world,
                    seen.light,
                    &hit.light_context(),
                    wi,
                    seen.point.as_ref(),
                );
                settings.heuristic.weight(
                    Technique::new(settings.bsdf_samples as f32, pdf),
                    &[Technique::new(settings.light_samples as f32, light_pdf)],
                )
            } else {
                1.0
            };
            let visibility = Ray {
                t_max: seen.distance,
                ..ray
            };
            let contribution = f_cos * seen.radiance * (weight / pdf.value());
            emitter_rays.push(visibility, pixel, contribution);
        }
    }
}

/// The density of the light technique for the direction `wi` from `ctx`,
/// which meets `light` at `point`: the light's own solid-angle density, times
/// its pick probability with `Total`.
fn light_technique_pdf(
    settings: &DirectSettings,
    world: &World,
    light: usize,
    ctx: &LightContext,
    wi: Vec3,
    point: Option<&LightPoint>,
) -> Pdf<SolidAngle> {
    let pdf = world.lights()[light].pdf(ctx, wi, point, LightSampling::SolidAngle);
    match settings.allocation {
        LightAllocation::PerLight => pdf,
        LightAllocation::Total => world.light_probability_with(settings.pick, light, ctx) * pdf,
    }
}
