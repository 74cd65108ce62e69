//! The batch every integrator works on: one sample of every pixel of a
//! tile (DESIGN §3.1, the wavefront structure). In: each pixel's sample
//! stream, camera ray and first hit. Out: each pixel's estimate. In between,
//! each integrator queues the rays its estimates wait on in queues of its
//! own ([`super::Scratch`], [`super::queues`]) and traces each queue with
//! one batch call, so that a packet backend sees whole batches. Every buffer
//! is kept across passes: after the first pass of a tile nothing allocates.

use sampling::PixelSample;

use super::Estimate;
use crate::geometry::Ray;
use crate::scene::Rgb;
use crate::world::{Coherence, SurfaceHit, World};

/// One sample of every pixel of a tile.
#[derive(Default)]
pub struct Batch {
    /// Each pixel's random numbers, camera ray and first hit, in pixel order
    /// (the path tracer swaps the rays and hits into its bounce queue).
    pub(super) pixels: Vec<PixelSample>,
    pub(super) camera_rays: Vec<Ray>,
    pub(super) first_hits: Vec<Option<SurfaceHit>>,
    /// The estimates, one per pixel, filled by [`super::Integrator::estimate_batch`].
    pub(super) estimates: Vec<Estimate>,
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
