//! Debug integrators: what the camera sees at the first hit, without lighting.

use glam::Vec3;

use super::Batch;
use crate::world::{SurfaceHit, World};

/// The material albedo at each first hit (black on a miss).
pub fn albedo(world: &World, batch: &mut Batch) {
    at_first_hits(batch, |hit| world.material(hit).albedo(hit.uv));
}

/// The shading normal at each first hit as `n · 0.5 + 0.5` (black on a miss).
pub fn normals(batch: &mut Batch) {
    at_first_hits(batch, |hit| hit.shading_normal * 0.5 + Vec3::splat(0.5));
}

/// Each pixel's estimate: `value` of its first hit, from its camera ray alone.
fn at_first_hits(batch: &mut Batch, value: impl Fn(&SurfaceHit) -> Vec3) {
    batch.reset_estimates(1);
    for (estimate, hit) in batch.estimates.iter_mut().zip(&batch.first_hits) {
        estimate.radiance = hit.as_ref().map_or(Vec3::ZERO, &value);
    }
}
