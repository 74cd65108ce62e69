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
use sampling::mis::power_heuristic2;
use sampling::pdf::{Pdf, SolidAngle};

use super::Estimate;
use super::dimensions;
use super::directions::{DirectionSampler, Shading};
use crate::light::LightSampling;
use crate::scene::Rgb;
use crate::world::{LightPick, SurfaceHit, World};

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
        }
    }
}

/// The path-traced radiance estimate along the camera ray from `origin`
/// along `direction`, whose closest hit (traced by the caller) is `first`.
pub fn radiance(
    settings: &PathSettings,
    world: &World,
    mut origin: Vec3,
    mut direction: Vec3,
    first: Option<SurfaceHit>,
    sample: &mut PixelSample,
) -> Estimate {
    let max_depth = u32::try_from(settings.max_depth).unwrap_or(u32::MAX);
    let mut estimate = Estimate::default();
    if max_depth == 0 {
        return estimate;
    }
    let mut throughput = Rgb::ONE;
    // The density of the bounce that produced `direction`; None for the camera
    // ray (emitters it sees get full weight).
    let mut bounce_pdf: Option<Pdf<SolidAngle>> = None;
    let mut previous = origin;
    let mut segments = 1u32;
    let mut first = Some(first);
    loop {
        estimate.rays += 1;
        let hit = first
            .take()
            .unwrap_or_else(|| world.intersect(origin, direction, f32::INFINITY));
        let camera_ray = bounce_pdf.is_none();
        let counts = !(camera_ray && settings.hide_emitters);
        let Some(hit) = hit else {
            if let Some(env) = world.environment()
                && counts
            {
                let weight = emission_weight(settings, world, env, previous, None, bounce_pdf);
                estimate.radiance += throughput * world.environment_radiance(direction) * weight;
            }
            break;
        };
        if let Some(light) = hit.light
            && counts
        {
            let emitted = world.emitted(&hit, -direction);
            if emitted != Rgb::ZERO {
                let surface = Some((hit.position, hit.geometric_normal));
                let weight = emission_weight(settings, world, light, previous, surface, bounce_pdf);
                estimate.radiance += throughput * emitted * weight;
            }
        }
        if segments >= max_depth {
            break;
        }

        let shading = Shading::new(world.material(&hit), &hit, -direction);
        // Vertex `segments − 1` draws from its dimension block.
        let vertex = segments - 1;
        if settings.nee {
            let (u_pick, u_light) = dimensions::light(sample, vertex);
            estimate.radiance += throughput
                * next_event(
                    settings,
                    world,
                    &hit,
                    &shading,
                    u_pick,
                    u_light,
                    &mut estimate.rays,
                );
        }

        // Continue the path.
        let (u_lobe, u_dir) = dimensions::direction(sample, vertex);
        let Some((wi, pdf)) = settings.bounce.sample(&shading, u_lobe, u_dir) else {
            break;
        };
        let f_cos = shading.material.eval(shading.wo, wi) * wi.z.abs();
        if f_cos == Rgb::ZERO {
            break;
        }
        throughput *= f_cos / pdf.value();
        bounce_pdf = Some(pdf);
        previous = hit.position;
        direction = shading.frame.to_world(wi);
        origin = world.spawn_origin(&hit, direction);
        segments += 1;

        if segments > settings.rr_depth {
            let u_roulette = dimensions::roulette(sample, vertex);
            let survival = throughput.max_element().min(0.95);
            if u_roulette >= survival {
                break;
            }
            throughput /= survival;
        }
    }
    estimate
}

/// One light sample at `hit`, MIS-weighted against the bounce technique.
fn next_event(
    settings: &PathSettings,
    world: &World,
    hit: &crate::world::SurfaceHit,
    shading: &Shading,
    u_pick: f32,
    u_light: glam::Vec2,
    rays: &mut u32,
) -> Rgb {
    let Some((light, pick)) = world.pick_light_with(settings.light_pick, u_pick) else {
        return Rgb::ZERO;
    };
    let Some(sample) = world.lights()[light].sample(hit.position, u_light, settings.light_sampling)
    else {
        return Rgb::ZERO;
    };
    if sample.radiance == Rgb::ZERO {
        return Rgb::ZERO;
    }
    let (f_cos, wi) = shading.eval(sample.wi);
    if f_cos == Rgb::ZERO {
        return Rgb::ZERO;
    }
    *rays += 1;
    if !world.unoccluded(hit, sample.wi, sample.distance) {
        return Rgb::ZERO;
    }
    if sample.is_delta {
        return f_cos * sample.radiance / pick.value();
    }
    let light_pdf = pick * sample.pdf;
    let weight = power_heuristic2(1.0, light_pdf, 1.0, settings.bounce.pdf(shading, wi));
    f_cos * sample.radiance * (weight / light_pdf.value())
}

/// The MIS weight of emission found by a bounce ray from `previous` that hit
/// `light` (at `surface`, point and normal; `None` for the environment),
/// against having sampled that light by next-event estimation; 1 for camera
/// rays and without NEE.
fn emission_weight(
    settings: &PathSettings,
    world: &World,
    light: usize,
    previous: Vec3,
    surface: Option<(Vec3, Vec3)>,
    bounce_pdf: Option<Pdf<SolidAngle>>,
) -> f32 {
    let Some(bounce_pdf) = bounce_pdf.filter(|_| settings.nee) else {
        return 1.0;
    };
    let (point, normal) = surface.unwrap_or((Vec3::ZERO, Vec3::ZERO));
    let light_pdf = world.light_probability_with(settings.light_pick, light)
        * world.lights()[light].pdf(previous, point, normal, settings.light_sampling);
    power_heuristic2(1.0, bounce_pdf, 1.0, light_pdf)
}
