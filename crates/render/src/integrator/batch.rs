//! The batch an integrator works on: one sample of every pixel of a tile
//! (DESIGN §3.1, the wavefront structure). In: each pixel's sample stream,
//! camera ray and first hit. Out: each pixel's estimate. In between, the
//! integrators queue the rays their estimates wait on — shadow rays with the
//! contribution each carries if unblocked, bounce rays with the path each
//! continues — and trace each queue with one batch call, so that a packet
//! backend sees whole batches. Every buffer is kept across passes: after the
//! first pass of a tile nothing allocates.

use sampling::PixelSample;

use super::Estimate;
use super::path::PathState;
use crate::geometry::Ray;
use crate::scene::Rgb;
use crate::world::{Coherence, SurfaceHit, World};

/// One sample of every pixel of a tile, and the integrators' queues.
#[derive(Default)]
pub struct Batch {
    /// Each pixel's random numbers, camera ray and first hit, in pixel order
    /// (the path tracer swaps the rays and hits into its bounce queue).
    pub(super) pixels: Vec<PixelSample>,
    pub(super) camera_rays: Vec<Ray>,
    pub(super) first_hits: Vec<Option<SurfaceHit>>,
    /// The estimates, one per pixel, filled by [`super::Integrator::estimate_batch`].
    pub(super) estimates: Vec<Estimate>,
    pub(super) shadows: ShadowQueue,
    /// The direct integrator's direction samples that met an emitter (or
    /// nothing, under an environment), waiting for their visibility up to it;
    /// and per pixel the sums of its light and direction samples.
    pub(super) emissions: ShadowQueue,
    pub(super) light_sums: Vec<Rgb>,
    pub(super) direction_sums: Vec<Rgb>,
    /// The path tracer's paths, one per pixel, and the rays of those that go
    /// on (payload: the pixel): those traced now, and those the shading of
    /// their hits queues.
    pub(super) paths: Vec<PathState>,
    pub(super) bounces: BounceQueue,
    pub(super) next_bounces: BounceQueue,
}

impl Batch {
    /// An empty batch; its buffers grow to the tile's size on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forget the previous pass's pixels.
    pub fn clear(&mut self) {
        self.pixels.clear();
        self.camera_rays.clear();
    }

    /// Add a pixel: its sample stream (after the film jitter) and camera ray.
    pub fn push_pixel(&mut self, sample: PixelSample, camera_ray: Ray) {
        self.pixels.push(sample);
        self.camera_rays.push(camera_ray);
    }

    /// Trace the camera rays, all at once (coherent).
    pub fn trace_camera_rays(&mut self, world: &World) {
        self.first_hits.resize(self.camera_rays.len(), None);
        world.intersect_batch(&self.camera_rays, &mut self.first_hits, Coherence::Coherent);
    }

    /// The estimates, in the order the pixels were pushed.
    pub fn estimates(&self) -> &[Estimate] {
        &self.estimates
    }

    /// One estimate per pixel, each starting at zero radiance and `rays` rays.
    pub(super) fn reset_estimates(&mut self, rays: u32) {
        let start = Estimate {
            radiance: Rgb::ZERO,
            rays,
        };
        self.estimates.clear();
        self.estimates.resize(self.pixels.len(), start);
    }
}

/// Shadow rays, each with the pixel it belongs to and the contribution it
/// adds there when nothing blocks it (next-event estimation is linear in the
/// visibility, so the rest of the estimate need not wait for the answer).
#[derive(Default)]
pub(super) struct ShadowQueue {
    rays: Vec<Ray>,
    /// Each ray's pixel and contribution, together: one push (capacity
    /// test) less per ray than two arrays.
    entries: Vec<(u32, Rgb)>,
    occluded: Vec<bool>,
}

impl ShadowQueue {
    pub(super) fn clear(&mut self) {
        self.rays.clear();
        self.entries.clear();
    }

    /// Queue `ray`, which adds `contribution` to pixel `pixel` if unblocked.
    /// Inline, so that the path tracer's shading keeps its state in registers.
    #[inline]
    pub(super) fn push(&mut self, ray: Ray, pixel: usize, contribution: Rgb) {
        self.rays.push(ray);
        self.entries.push((pixel as u32, contribution));
    }

    /// Trace the queued rays as one batch.
    pub(super) fn trace(&mut self, world: &World, coherence: Coherence) {
        self.occluded.resize(self.rays.len(), false);
        world.occluded_batch(&self.rays, &mut self.occluded, coherence);
    }

    /// The pixel and contribution of each unblocked ray, in queue order
    /// (after [`ShadowQueue::trace`]).
    pub(super) fn unoccluded(&self) -> impl Iterator<Item = (usize, Rgb)> + '_ {
        self.entries
            .iter()
            .zip(&self.occluded)
            .filter(|&(_, &occluded)| !occluded)
            .map(|(&(pixel, contribution), _)| (pixel as usize, contribution))
    }

    /// Add the contribution of every unblocked ray to its pixel's `sums`.
    pub(super) fn add_unoccluded(&self, sums: &mut [Rgb]) {
        for (pixel, contribution) in self.unoccluded() {
            sums[pixel] += contribution;
        }
    }
}

/// Bounce rays, each with the pixel whose path it continues, and their
/// closest hits once traced.
#[derive(Default)]
pub(super) struct BounceQueue {
    rays: Vec<Ray>,
    pixels: Vec<u32>,
    hits: Vec<Option<SurfaceHit>>,
}

impl BounceQueue {
    pub(super) fn clear(&mut self) {
        self.rays.clear();
        self.pixels.clear();
    }

    pub(super) fn is_empty(&self) -> bool {
        self.rays.is_empty()
    }

    /// Queue `ray`, which continues pixel `pixel`'s path (inline, as
    /// [`ShadowQueue::push`]).
    #[inline]
    pub(super) fn push(&mut self, ray: Ray, pixel: usize) {
        self.rays.push(ray);
        self.pixels.push(pixel as u32);
    }

    /// Make `rays` with their `hits` (ray i from pixel i) the traced rays,
    /// swapping buffers with them (no copy): `rays` and `hits` are left with
    /// this queue's old buffers, to be refilled.
    pub(super) fn swap_in(&mut self, rays: &mut Vec<Ray>, hits: &mut Vec<Option<SurfaceHit>>) {
        std::mem::swap(&mut self.rays, rays);
        std::mem::swap(&mut self.hits, hits);
        self.pixels.clear();
        self.pixels.extend(0..self.rays.len() as u32);
    }

    /// Trace the queued rays as one batch.
    pub(super) fn trace(&mut self, world: &World, coherence: Coherence) {
        self.hits.resize(self.rays.len(), None);
        world.intersect_batch(&self.rays, &mut self.hits, coherence);
    }

    /// Each ray's pixel, ray and closest hit, in queue order (after
    /// [`BounceQueue::trace`]).
    pub(super) fn results(&self) -> impl Iterator<Item = (usize, &Ray, Option<&SurfaceHit>)> + '_ {
        self.pixels
            .iter()
            .zip(&self.rays)
            .zip(&self.hits)
            .map(|((&pixel, ray), hit)| (pixel as usize, ray, hit.as_ref()))
    }
}
