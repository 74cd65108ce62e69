//! Unidirectional path tracing with next-event estimation, MIS and Russian
//! roulette (DESIGN.md §1.3; Veach 1997 §9; Mitsuba 3's `path`).
//!
//! At every vertex one light is picked from a discrete distribution and
//! sampled (by solid angle where available, or by area) — the direct
//! integrator's light techniques — and one direction is drawn by the bounce
//! technique (the material's sampling, or for teaching cosine or uniform). Both
//! estimate direct lighting; the power heuristic (β = 2) weights each against
//! the other, so an emitter hit by a bounce ray counts with the weight
//! p_bounce² / (p_bounce² + p_light²): the indirect rays integrate over all of
//! Ω+, with the directions that see a light shared with next-event estimation
//! by the MIS weights. With `nee` off, emission is counted on hit with weight 1
//! — the same expected image.
//!
//! `max_depth` counts path segments, as in Mitsuba: 1 shows emitters seen by the
//! camera, 2 adds direct lighting, 3 one bounce of indirect light, −1 is
//! unbounded. Roulette from `rr_depth` segments on survives with probability
//! min(max throughput channel, 0.95) and divides by it: no bias, no clamping.

use glam::Vec3;
use sampling::PixelSample;
use sampling::mis;
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::Estimate;
use super::batch::Batch;
use super::dimensions;
use super::directions::{DirectionSampler, Shading};
use super::queues::{BounceQueue, VisibilityQueue};
use super::ris::{Resampler, RisSettings};
use crate::geometry::{Ray, SpawnOrigins};
use crate::light::{LightContext, LightPoint, LightSampling};
use crate::scene::Rgb;
use crate::world::{Coherence, LightPick, SurfaceHit, World};

/// The parameters of the path tracer (Mitsuba's `path`, plus teaching knobs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathSettings {
    /// Maximum number of path segments; −1 for unbounded.
    pub max_depth: i32,
    /// Number of segments after which Russian roulette starts.
    pub rr_depth: u32,
    /// Whether emitters seen directly by the camera are hidden.
    pub hide_emitters: bool,
    /// Next-event estimation (light sampling at every vertex) on or off.
    pub nee: bool,
    /// How bounce directions are drawn.
    pub bounce: DirectionSampler,
    /// How lights are sampled for next-event estimation.
    pub light_sampling: LightSampling,
    /// Which discrete distribution picks the light for next-event estimation.
    pub light_pick: LightPick,
    /// Next-event estimation by resampling ([`super::ris`]): its candidates
    /// are light samples as above (or the light/BSDF mixture), the one kept
    /// weighted against the bounce by the power heuristic of its light
    /// density. `None`: one light sample.
    pub nee_ris: Option<RisSettings>,
}

impl PathSettings {
    /// Mitsuba's `path` with the given depths: NEE with lights picked ∝ power
    /// and sampled by [`LightSampling::Auto`], BSDF bounces.
    pub fn new(max_depth: i32, rr_depth: u32) -> Self {
        Self {
            max_depth,
            rr_depth,
            hide_emitters: false,
            nee: true,
            bounce: DirectionSampler::Bsdf,
            light_sampling: LightSampling::Auto,
            light_pick: LightPick::Power,
            nee_ris: None,
        }
    }
}

/// A path between two vertices: what its next vertex needs.
#[derive(Clone, Copy, Debug)]
struct PathState {
    throughput: Rgb,
    /// The density of the bounce that produced the current ray; None for the
    /// camera ray (emitters it sees get full weight).
    bounce_pdf: Option<Pdf<SolidAngle>>,
    /// Where the current ray starts (the previous vertex, not offset, with
    /// its shading normal; none for the camera), as light picks see it.
    previous: LightContext,
    /// Segments so far, the current one included.
    segments: u32,
}

/// The path tracer's queues, kept across passes: the paths, one per pixel,
/// their shadow rays, and the rays of those that go on (payload: the pixel):
/// those traced now, and those the shading of their hits queues.
#[derive(Default)]
pub struct Queues {
    paths: Vec<PathState>,
    shadows: VisibilityQueue,
    bounces: BounceQueue,
    next_bounces: BounceQueue,
}

/// The path-traced estimates of a batch of camera rays (traced by the
/// caller), vertex by vertex over the whole batch: each round shades the
/// paths' current hits, queues their shadow rays (traced as one batch and
/// added before the next round, so every path adds its terms in the order of
/// one path at a time) and their bounce rays, traced as one batch for the
/// next round.
pub fn estimate_batch(
    settings: &PathSettings,
    world: &World,
    batch: &mut Batch,
    queues: &mut Queues,
) {
    batch.reset_estimates(0);
    let max_depth = u32::try_from(settings.max_depth).unwrap_or(u32::MAX);
    if max_depth == 0 {
        return;
    }
    let Batch {
        pixels,
        camera_rays,
        first_hits,
        estimates,
    } = batch;
    let Queues {
        paths,
        shadows,
        bounces,
        next_bounces,
    } = queues;
    paths.clear();
    paths.extend(camera_rays.iter().map(|ray| PathState {
        throughput: Rgb::ONE,
        bounce_pdf: None,
        previous: LightContext::at(ray.origin),
        segments: 1,
    }));
    let tracer = Tracer {
        settings,
        world,
        max_depth,
    };
    shadows.clear();
    next_bounces.clear();
    let mut round = Round {
        pixels,
        paths,
        estimates,
        shadows,
        next: next_bounces,
    };
    // The camera rays and their hits, swapped into the bounce queue, are the
    // first round: one loop shades every round, with the shading inlined
    // once (a second inlined copy left next-event estimation a call).
    bounces.swap_in(camera_rays, first_hits);
    loop {
        for (pixel, ray, hit) in bounces.results() {
            tracer.shade(&mut round, pixel, ray.direction, hit);
        }
        round.shadows.trace(world, Coherence::Incoherent);
        for (pixel, contribution) in round.shadows.unoccluded() {
            round.estimates[pixel].radiance += contribution;
        }
        if round.next.is_empty() {
            break;
        }
        std::mem::swap(bounces, round.next);
        bounces.trace(world, Coherence::Incoherent);
        round.shadows.clear();
        round.next.clear();
    }
}

/// The path tracer's settings, for shading vertices.
struct Tracer<'a> {
    settings: &'a PathSettings,
    world: &'a World,
    max_depth: u32,
}

/// What shading one round of vertices writes: every path's sample stream,
/// state and estimate, the shadow rays, and the next round's bounce rays.
struct Round<'a> {
    pixels: &'a mut [PixelSample],
    paths: &'a mut [PathState],
    estimates: &'a mut [Estimate],
    shadows: &'a mut VisibilityQueue,
    next: &'a mut BounceQueue,
}

impl Tracer<'_> {
    /// Shade the vertex where pixel `pixel`'s current ray (along `direction`)
    /// meets `hit`: count emission, queue next-event estimation's shadow ray,
    /// and queue the bounce ray unless the path ends here. The hit by
    /// reference: a copy of it per call cost more than the loads. Always
    /// inlined into [`estimate_batch`]'s one loop, as a profile-guided build
    /// does.
    #[inline(always)]
    fn shade(&self, round: &mut Round, pixel: usize, direction: Vec3, hit: Option<&SurfaceHit>) {
        let &Self {
            settings,
            world,
            max_depth,
        } = self;
        let sample = &mut round.pixels[pixel];
        let path = &mut round.paths[pixel];
        let estimate = &mut round.estimates[pixel];
        estimate.rays += 1;
        let camera_ray = path.bounce_pdf.is_none();
        let counts = !(camera_ray && settings.hide_emitters);
        let Some(hit) = hit else {
            if let Some(env) = world.environment()
                && counts
            {
                let weight = emission_weight(
                    settings,
                    world,
                    env,
                    &path.previous,
                    direction,
                    None,
                    path.bounce_pdf,
                );
                estimate.radiance +=
                    path.throughput * world.environment_radiance(direction) * weight;
            }
            return;
        };
        if let Some(light) = hit.light.map(|l| l as usize)
            && counts
        {
            let emitted = world.emitted(hit, -direction);
            if emitted != Rgb::ZERO {
                let weight = emission_weight(
                    settings,
                    world,
                    light,
                    &path.previous,
                    direction,
                    Some(&hit.light_point()),
                    path.bounce_pdf,
                );
                estimate.radiance += path.throughput * emitted * weight;
            }
        }
        if path.segments >= max_depth {
            return;
        }

        let shading = Shading::new(world.material(hit), hit, -direction);
        let mut origins = hit.spawn_origins();
        // Vertex `segments − 1` draws from its dimension block (after the
        // camera's, if it has one).
        let vertex = path.segments - 1 + world.first_block();
        if settings.nee
            && let Some((ray, value)) = next_event(
                settings,
                world,
                hit,
                &shading,
                &mut origins,
                sample,
                vertex,
                &mut estimate.rays,
            )
        {
            estimate.rays += 1;
            round.shadows.push(ray, pixel, path.throughput * value);
        }

        // Continue the path.
        let u_dir = dimensions::direction(sample, vertex);
        let lobe = || dimensions::lobe(sample, vertex);
        let Some((wi, pdf, f)) = settings.bounce.sample_eval(&shading, lobe, u_dir) else {
            return;
        };
        let f_cos = f * wi.z.abs();
        if f_cos == Rgb::ZERO {
            return;
        }
        path.throughput *= f_cos / pdf.value();
        path.bounce_pdf = Some(pdf);
        path.previous = hit.light_context();
        path.segments += 1;

        if path.segments > settings.rr_depth {
            let u_roulette = dimensions::roulette(sample, vertex);
            let survival = path.throughput.max_element().min(0.95);
            if u_roulette >= survival {
                return;
            }
            path.throughput /= survival;
        }
        let direction = shading.frame.to_world(wi);
        let ray = Ray {
            origin: origins.towards(direction),
            direction,
            t_max: f32::INFINITY,
        };
        if path.segments < max_depth {
            round.next.push(ray, pixel);
            return;
        }
        // The last segment: its end can only add emission, so the emitters
        // alone are tested, and what one adds is queued with a visibility
        // test up to it (the closest hit without tracing the whole scene).
        estimate.rays += 1;
        let Some(seen) = world.emission_along(&ray) else {
            return;
        };
        if seen.radiance == Rgb::ZERO {
            return;
        }
        let weight = emission_weight(
            settings,
            world,
            seen.light,
            &path.previous,
            ray.direction,
            seen.point.as_ref(),
            path.bounce_pdf,
        );
        let visibility = Ray {
            t_max: seen.distance,
            ..ray
        };
        round
            .shadows
            .push(visibility, pixel, path.throughput * seen.radiance * weight);
    }
}

/// One light sample at `hit` (ray origins `origins`), drawn from dimension
/// block `vertex` of `numbers` (or resampled, with its candidates' rays to
/// the emitters counted in `rays`) and MIS-weighted against the bounce
/// technique: its shadow ray and what it adds if that is unblocked; `None`
/// when it adds nothing whatever the visibility.
#[allow(clippy::too_many_arguments)]
fn next_event(
    settings: &PathSettings,
    world: &World,
    hit: &SurfaceHit,
    shading: &Shading,
    origins: &mut SpawnOrigins,
    numbers: &mut PixelSample,
    vertex: u32,
    rays: &mut u32,
) -> Option<(Ray, Rgb)> {
    if let Some(ris) = settings.nee_ris {
        let resampler = Resampler {
            world,
            hit,
            shading,
            pick: settings.light_pick,
            sampling: settings.light_sampling,
        };
        let block = |i| dimensions::path_candidate(vertex, ris.candidates, i);
        let kept = resampler.sample(ris, numbers, block, rays)?;
        let weight = kept.light_pdf.map_or(1.0, |light_pdf| {
            let (_, bounce_pdf) = shading.eval_pdf(settings.bounce, kept.wi);
            power_heuristic(light_pdf, bounce_pdf)
        });
        let ray = world.shadow_ray(origins, kept.wi, kept.distance);
        return Some((ray, kept.value * weight));
    }
    let ctx = hit.light_context();
    let (light, pick) = world.choose_light(settings.light_pick, &ctx, || {
        dimensions::light_pick(numbers, vertex)
    })?;
    let u_light = dimensions::light_point(numbers, vertex);
    let sample = world.lights()[light].sample(&ctx, u_light, settings.light_sampling)?;
    if sample.radiance == Rgb::ZERO {
        return None;
    }
    let (f_cos, bounce_pdf) = shading.eval_pdf(settings.bounce, sample.wi);
    if f_cos == Rgb::ZERO {
        return None;
    }
    let ray = world.shadow_ray(origins, sample.wi, sample.distance);
    let Density::Continuous(pdf) = sample.pdf else {
        // A delta light: probability 1 (times the pick's), weight 1.
        return Some((ray, f_cos * sample.radiance / pick.value()));
    };
    let light_pdf = pick * pdf;
    let weight = power_heuristic(light_pdf, bounce_pdf);
    Some((ray, f_cos * sample.radiance * (weight / light_pdf.value())))
}

/// The MIS weight of emission found by a bounce ray from `previous` along
/// `direction` that hit `light` (at `point`; `None` for the environment),
/// against having sampled that light by next-event estimation; 1 for camera
/// rays and without NEE.
fn emission_weight(
    settings: &PathSettings,
    world: &World,
    light: usize,
    previous: &LightContext,
    direction: Vec3,
    point: Option<&LightPoint>,
    bounce_pdf: Option<Pdf<SolidAngle>>,
) -> f32 {
    let Some(bounce_pdf) = bounce_pdf.filter(|_| settings.nee) else {
        return 1.0;
    };
    let light_pdf = world.light_probability_with(settings.light_pick, light, previous)
        * world.lights()[light].pdf(previous, direction, point, settings.light_sampling);
    power_heuristic(bounce_pdf, light_pdf)
}

/// The power heuristic weight of one sample of density `this` against one of
/// density `other` ([`mis::power_heuristic2`] with counts 1). Left to the
/// compiler, which inlines it since the shading is one inlined copy (as a
/// call it cost more there).
fn power_heuristic(this: Pdf<SolidAngle>, other: Pdf<SolidAngle>) -> f32 {
    mis::power_heuristic2(1.0, this, 1.0, other)
}
