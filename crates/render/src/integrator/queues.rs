//! The queues in which integrators hold the rays their estimates wait on,
//! each traced with one batch call: visibility rays with the contribution
//! each adds if unblocked (and the mean of a pixel's unblocked ones), and
//! bounce rays with the path each continues.

use super::Estimate;
use crate::geometry::Ray;
use crate::scene::Rgb;
use crate::world::{Coherence, SurfaceHit, World};

/// Visibility rays — shadow rays to light samples, and rays up to the
/// emitter a direction sample met — each with the pixel it belongs to and
/// the contribution it adds there when nothing blocks it (the estimators are
/// linear in the visibility, so the rest of the estimate need not wait for
/// the answer).
#[derive(Default)]
pub(super) struct VisibilityQueue {
    rays: Vec<Ray>,
    /// Each ray's pixel and contribution, together: one push (capacity
    /// test) less per ray than two arrays.
    entries: Vec<(u32, Rgb)>,
    occluded: Vec<bool>,
}

impl VisibilityQueue {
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
    /// (after [`VisibilityQueue::trace`]).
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

/// Zeroes the pixels' `sums` of a half that queues `per_pixel` rays per
/// pixel, where there are sums: with more than one (see [`add_means`]).
pub(super) fn start_sums(per_pixel: u32, pixels: usize, sums: &mut Vec<Rgb>) {
    if per_pixel > 1 {
        sums.clear();
        sums.resize(pixels, Rgb::ZERO);
    }
}

/// Add to each pixel's estimate the sum of its unblocked contributions in
/// `queue` (traced), and in the `sums` of earlier flushes (started by
/// [`start_sums`]), divided by `count`; `per_pixel`: how many each pixel
/// queued at most. With one, a pixel's sum is its contribution itself
/// (`0 + c = c`, and `count` is 1), added without a buffer of sums.
pub(super) fn add_means(
    queue: &VisibilityQueue,
    per_pixel: u32,
    count: u32,
    estimates: &mut [Estimate],
    sums: &mut [Rgb],
) {
    if per_pixel == 1 {
        for (pixel, contribution) in queue.unoccluded() {
            estimates[pixel].radiance += contribution;
        }
        return;
    }
    queue.add_unoccluded(sums);
    for (estimate, &sum) in estimates.iter_mut().zip(&*sums) {
        estimate.radiance += sum / count as f32;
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
    /// [`VisibilityQueue::push`]).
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
