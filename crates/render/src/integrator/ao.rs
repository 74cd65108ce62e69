//! Ambient occlusion: the cosine-weighted fraction of the hemisphere above
//! the first surface the camera sees that is open up to a distance r,
//!
//! ```text
//! AO(p) = 1/π ∫_{Ω+} V_r(p, ω) cos θ dω  ∈ [0, 1],
//! ```
//!
//! estimated with N directions of one of the lecture's hemisphere warps:
//! `V cos θ / (π p(ω))` — `V` under cosine sampling (p = cos θ / π), `2 V cos θ`
//! under uniform sampling (p = 1/2π), `π V sin θ cos θ` under the regular θ/φ
//! map (p = 1/(π² sin θ)). The framework's first exercise: no light, no
//! material, one visibility ray per sample. An open plane has AO = 1; a point
//! under a parallel plane at height h with r ≥ h has AO = (h/r)² (the
//! directions with cos θ > h/r reach the cover within r). Camera rays that
//! miss give 0. The hemisphere is the shading normal's, on the camera's side.

use std::f32::consts::FRAC_1_PI;

use super::Batch;
use super::dimensions;
use super::directions::{DirectionSampler, Shading};
use super::queues::{VisibilityQueue, add_means, start_sums};
use crate::geometry::Ray;
use crate::scene::Rgb;
use crate::world::{Coherence, World};

/// The knobs of ambient occlusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoSettings {
    /// How directions are drawn: uniform, θ/φ or cosine (never the BSDF's).
    pub sampler: DirectionSampler,
    /// Occluders farther than this do not count (∞: any occluder).
    pub distance: f32,
    /// Directions per shading point.
    pub samples: u32,
}

impl AoSettings {
    /// The samplers ambient occlusion accepts, by their direct strategies' names.
    pub const SAMPLERS: [(&'static str, DirectionSampler); 3] = [
        ("uniform-hemisphere", DirectionSampler::UniformHemisphere),
        ("theta-phi", DirectionSampler::ThetaPhi),
        ("cosine", DirectionSampler::Cosine),
    ];

    /// The sampler called `name`, or an error listing the names.
    pub fn parse_sampler(name: &str) -> Result<DirectionSampler, String> {
        sampling::names::parse_name(
            &Self::SAMPLERS,
            name,
            |(n, _)| n,
            "ambient occlusion sampling",
        )
        .map(|(_, sampler)| sampler)
    }

    /// The name of `self.sampler`.
    pub fn sampler_name(&self) -> &'static str {
        Self::SAMPLERS
            .iter()
            .find(|(_, s)| *s == self.sampler)
            .map_or("bsdf", |(name, _)| name)
    }

    /// Fails unless the sampler is a hemisphere warp, the distance positive
    /// (not NaN) and there is at least one sample.
    pub fn check(&self) -> Result<(), String> {
        if self.sampler == DirectionSampler::Bsdf {
            return Err("ambient occlusion samples uniform-hemisphere, theta-phi or cosine".into());
        }
        if self.distance.is_nan() || self.distance <= 0.0 {
            return Err(format!(
                "the occlusion distance {} is not a positive length",
                self.distance
            ));
        }
        if self.samples == 0 {
            return Err("ambient occlusion needs at least 1 sample".into());
        }
        Ok(())
    }
}

/// The queues of ambient occlusion, kept across passes.
#[derive(Default)]
pub struct Queues {
    /// The occlusion rays, each adding `cos θ / (π p N)` if open.
    rays: VisibilityQueue,
    /// Per pixel, the sum of its open samples.
    sums: Vec<Rgb>,
}

/// The ambient occlusion of each first hit of `batch` (camera rays traced
/// by the caller): every pixel queues its occlusion rays, traced as one
/// batch; each open one adds its weight.
pub fn estimate_batch(
    settings: &AoSettings,
    world: &World,
    batch: &mut Batch,
    queues: &mut Queues,
) {
    batch.reset_estimates(1);
    let Queues { rays, sums } = queues;
    rays.clear();
    for (pixel, ((sample, camera_ray), first)) in batch
        .pixels
        .iter_mut()
        .zip(&batch.camera_rays)
        .zip(&batch.first_hits)
        .enumerate()
    {
        let Some(hit) = first else { continue };
        let shading = Shading::new(world.material(hit), hit, -camera_ray.direction);
        for k in 0..settings.samples {
            // Blocks after a lens's (`World::first_block`), as every integrator's.
            let u = dimensions::direction(sample, k + world.first_block());
            // Hemisphere warps have no lobes to choose.
            let Some((wi_local, pdf)) = settings.sampler.sample(&shading, || 0.0, u) else {
                continue;
            };
            let wi = shading.frame.to_world(wi_local);
            batch.estimates[pixel].rays += 1;
            let ray = Ray {
                origin: world.spawn_origin(hit, wi),
                direction: wi,
                t_max: settings.distance,
            };
            let weight = wi_local.z.abs() * FRAC_1_PI / pdf.value();
            rays.push(ray, pixel, Rgb::splat(weight));
        }
    }
    rays.trace(world, Coherence::Incoherent);
    let n = settings.samples;
    start_sums(n, batch.estimates.len(), sums);
    add_means(rays, n, n, &mut batch.estimates, sums);
}
