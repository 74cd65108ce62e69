//! The constant environment (Mitsuba's `constant`): the same radiance from
//! every direction at infinity, sampled uniformly on the sphere.

use std::f32::consts::PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};
use sampling::warp;

use super::{Emitter, LightContext, LightPoint, LightSample, LightSampling, rgb};
use crate::scene::Rgb;
use crate::scene::validate::check_emission;

/// Radiance `radiance` from every direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantLight {
    /// Radiance per channel.
    pub radiance: Rgb,
}

impl fmt::Display for ConstantLight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "constant, radiance {}", rgb(self.radiance))
    }
}

impl Emitter for ConstantLight {
    const NAME: &'static str = "constant";

    /// A direction uniform on the sphere.
    #[inline]
    fn sample(&self, _: &LightContext, u: Vec2, _: LightSampling) -> Option<LightSample> {
        Some(LightSample {
            wi: warp::sample_uniform_sphere(u),
            distance: f32::INFINITY,
            radiance: self.radiance,
            pdf: Density::Continuous(warp::uniform_sphere_pdf()),
        })
    }

    /// The density of any direction, 1 / 4π.
    #[inline]
    fn pdf(
        &self,
        _: &LightContext,
        _: Vec3,
        _: Option<&LightPoint>,
        _: LightSampling,
    ) -> Pdf<SolidAngle> {
        warp::uniform_sphere_pdf()
    }

    /// The power through a disk of radius 1, π · 4π L (scene-size free).
    fn power(&self) -> Rgb {
        self.radiance * (4.0 * PI * PI)
    }

    fn check(&self) -> Result<(), String> {
        check_emission(self.radiance, "its value")
    }

    /// The same radiance along every direction.
    #[inline]
    fn radiance_from_infinity(&self, _direction: Vec3) -> Rgb {
        self.radiance
    }

    fn is_infinite(&self) -> bool {
        true
    }
}
