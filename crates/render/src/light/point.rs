//! Point lights (Mitsuba's `point`): isotropic, a delta in position, so that
//! only light sampling reaches them.

use std::f32::consts::PI;

use glam::Vec3;
use sampling::pdf::Density;

use super::{LightContext, LightSample};
use crate::scene::Rgb;

/// An isotropic point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3,
    /// Radiant intensity (W/sr) per channel.
    pub intensity: Rgb,
}

impl PointLight {
    /// The direction to the light and the radiance I / d² it brings; `None`
    /// at the light itself.
    #[inline]
    pub fn sample(&self, ctx: &LightContext) -> Option<LightSample> {
        let to = self.position - ctx.position;
        let d2 = to.length_squared();
        if d2 == 0.0 {
            return None;
        }
        let distance = d2.sqrt();
        Some(LightSample {
            wi: to / distance,
            distance,
            radiance: self.intensity / d2,
            pdf: Density::Delta,
        })
    }

    /// Total power, 4π I.
    pub fn power(&self) -> Rgb {
        self.intensity * (4.0 * PI)
    }
}
