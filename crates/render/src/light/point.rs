//! Point lights (Mitsuba's `point`): isotropic, a delta in position, so that
//! only light sampling reaches them.

use std::f32::consts::PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::{Emitter, LightBounds, LightContext, LightPoint, LightSample, LightSampling, rgb};
use crate::scene::Rgb;
use crate::scene::validate::{check_emission, check_finite};

/// An isotropic point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3,
    /// Radiant intensity (W/sr) per channel.
    pub intensity: Rgb,
}

impl fmt::Display for PointLight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "point at {}, intensity {}",
            rgb(self.position),
            rgb(self.intensity)
        )
    }
}

impl Emitter for PointLight {
    const NAME: &'static str = "point";

    /// The direction to the light and the radiance I / d² it brings; `None`
    /// at the light itself.
    #[inline]
    fn sample(&self, ctx: &LightContext, _u: Vec2, _: LightSampling) -> Option<LightSample> {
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

    /// No direction sample can hit it.
    #[inline]
    fn pdf(
        &self,
        _: &LightContext,
        _: Vec3,
        _: Option<&LightPoint>,
        _: LightSampling,
    ) -> Pdf<SolidAngle> {
        Pdf::ZERO
    }

    /// 4π I.
    fn power(&self) -> Rgb {
        self.intensity * (4.0 * PI)
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&[self.position], "position")?;
        check_emission(self.intensity, "its value")
    }

    fn is_delta(&self) -> bool {
        true
    }

    /// The point, emitting in every direction.
    fn bounds(&self) -> Option<LightBounds> {
        Some(LightBounds {
            bounds: crate::geometry::Bounds3 {
                min: self.position,
                max: self.position,
            },
            power: self.power().element_sum() / 3.0,
            axis: Vec3::Z,
            cos_normals: -1.0,
            cos_emission: 0.0,
        })
    }
}
