//! Directional lights (Mitsuba's `directional`): light from one direction at
//! infinity, of a given irradiance on a surface facing it — a delta in
//! direction, so that only light sampling reaches it.

use std::f32::consts::PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::{Emitter, LightContext, LightPoint, LightSample, LightSampling, rgb};
use crate::scene::Rgb;
use crate::scene::validate::{check_emission, check_finite};

/// Light travelling along `direction` with `irradiance`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction the light travels in.
    pub direction: Vec3,
    /// Irradiance (W/m²) per channel on a surface facing the light.
    pub irradiance: Rgb,
}

impl fmt::Display for DirectionalLight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "directional along {}, irradiance {}",
            rgb(self.direction),
            rgb(self.irradiance)
        )
    }
}

impl Emitter for DirectionalLight {
    const NAME: &'static str = "directional";

    /// Towards the light, −direction, at infinity, bringing the irradiance
    /// (the delta's weight).
    #[inline]
    fn sample(&self, _: &LightContext, _u: Vec2, _: LightSampling) -> Option<LightSample> {
        Some(LightSample {
            wi: -self.direction,
            distance: f32::INFINITY,
            radiance: self.irradiance,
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

    /// The power through a disk of radius 1 facing it, π E (scene-size free,
    /// as the environment's).
    fn power(&self) -> Rgb {
        self.irradiance * PI
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&[self.direction], "direction")?;
        check_emission(self.irradiance, "its irradiance")?;
        if (self.direction.length() - 1.0).abs() < 1e-4 {
            Ok(())
        } else {
            Err(format!(
                "its direction {} is not a unit vector",
                self.direction
            ))
        }
    }

    fn is_delta(&self) -> bool {
        true
    }
}
