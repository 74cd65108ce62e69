//! The constant environment (Mitsuba's `constant`): the same radiance from
//! every direction at infinity, sampled uniformly on the sphere.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};
use sampling::warp;

use super::LightSample;
use crate::scene::Rgb;

/// Radiance `radiance` from every direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantLight {
    /// Radiance per channel.
    pub radiance: Rgb,
}

impl ConstantLight {
    /// A direction uniform on the sphere.
    #[inline]
    pub fn sample(&self, u: Vec2) -> LightSample {
        LightSample {
            wi: warp::sample_uniform_sphere(u),
            distance: f32::INFINITY,
            radiance: self.radiance,
            pdf: Density::Continuous(warp::uniform_sphere_pdf()),
        }
    }

    /// The density of any direction, 1 / 4π.
    #[inline]
    pub fn pdf(&self, _wi: Vec3) -> Pdf<SolidAngle> {
        warp::uniform_sphere_pdf()
    }

    /// The radiance arriving along any direction.
    #[inline]
    pub fn radiance(&self, _direction: Vec3) -> Rgb {
        self.radiance
    }

    /// The power through a disk of radius 1, π · 4π L (scene-size free).
    pub fn power(&self) -> Rgb {
        self.radiance * (4.0 * PI * PI)
    }
}
