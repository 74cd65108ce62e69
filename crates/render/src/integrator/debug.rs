//! Debug integrators: what the camera sees at the first hit, without lighting.

use glam::Vec3;

use super::Estimate;
use crate::world::{SurfaceHit, World};

/// The material albedo at the first hit (black on a miss).
pub fn albedo(world: &World, first: Option<SurfaceHit>) -> Estimate {
    let radiance = first.map_or(Vec3::ZERO, |hit| world.material(&hit).albedo());
    Estimate { radiance, rays: 1 }
}

/// The shading normal at the first hit, mapped from [−1, 1] to [0, 1].
pub fn normals(first: Option<SurfaceHit>) -> Estimate {
    let radiance = first.map_or(Vec3::ZERO, |hit| {
        hit.shading_normal * 0.5 + Vec3::splat(0.5)
    });
    Estimate { radiance, rays: 1 }
}
