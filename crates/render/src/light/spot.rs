//! Spot lights (Mitsuba's `spot`): a point light whose intensity falls off
//! from its axis, a delta in position, so that only light sampling reaches
//! them.
//!
//! Mitsuba's falloff, linear in the angle θ from the axis: 1 inside the beam
//! (θ ≤ `beam_width`), (cutoff − θ) / (cutoff − beam) between the beam and
//! the cutoff, 0 beyond `cutoff_angle` (src/emitters/spot.cpp).

use std::f32::consts::PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::{Emitter, LightBounds, LightContext, LightPoint, LightSample, LightSampling, rgb};
use crate::scene::Rgb;
use crate::scene::validate::{check_emission, check_finite};

/// A spot light at `position` shining along `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotLight {
    /// Position.
    pub position: Vec3,
    /// Unit direction of the beam's axis.
    pub axis: Vec3,
    /// Radiant intensity (W/sr) per channel on the axis.
    pub intensity: Rgb,
    /// The full-intensity half-angle, radians.
    pub beam_width: f32,
    /// The half-angle beyond which nothing is emitted, radians.
    pub cutoff_angle: f32,
}

impl SpotLight {
    /// Mitsuba's falloff at angle `cos_theta` from the axis.
    #[inline]
    pub fn falloff(&self, cos_theta: f32) -> f32 {
        if cos_theta <= self.cutoff_angle.cos() {
            return 0.0;
        }
        if cos_theta >= self.beam_width.cos() {
            return 1.0;
        }
        ((self.cutoff_angle - cos_theta.clamp(-1.0, 1.0).acos())
            / (self.cutoff_angle - self.beam_width))
            .clamp(0.0, 1.0)
    }
}

impl fmt::Display for SpotLight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "spot at {} along {}, intensity {}, beam {:.2}°, cutoff {:.2}°",
            rgb(self.position),
            rgb(self.axis),
            rgb(self.intensity),
            self.beam_width.to_degrees(),
            self.cutoff_angle.to_degrees()
        )
    }
}

impl Emitter for SpotLight {
    const NAME: &'static str = "spot";

    /// The direction to the light and the radiance I f(θ) / d² it brings;
    /// `None` at the light itself or outside the cone.
    #[inline]
    fn sample(&self, ctx: &LightContext, _u: Vec2, _: LightSampling) -> Option<LightSample> {
        let to = self.position - ctx.position;
        let d2 = to.length_squared();
        if d2 == 0.0 {
            return None;
        }
        let distance = d2.sqrt();
        let wi = to / distance;
        let falloff = self.falloff(-wi.dot(self.axis));
        if falloff == 0.0 {
            return None;
        }
        Some(LightSample {
            wi,
            distance,
            radiance: self.intensity * (falloff / d2),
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

    /// ∫ I f dω: 2π I (1 − cos beam) plus the linear ramp to the cutoff,
    /// by the midpoint rule in θ.
    fn power(&self) -> Rgb {
        const STEPS: u32 = 256;
        let (beam, cutoff) = (self.beam_width, self.cutoff_angle);
        let inner = 2.0 * PI * (1.0 - beam.cos());
        let step = (cutoff - beam) / STEPS as f32;
        let ramp: f32 = (0..STEPS)
            .map(|i| {
                let theta = beam + (i as f32 + 0.5) * step;
                2.0 * PI * theta.sin() * self.falloff(theta.cos()) * step
            })
            .sum();
        self.intensity * (inner + ramp)
    }

    fn check(&self) -> Result<(), String> {
        check_finite(&[self.position, self.axis], "position and axis")?;
        check_emission(self.intensity, "its intensity")?;
        if (self.axis.length() - 1.0).abs() >= 1e-4 {
            return Err(format!("its axis {} is not a unit vector", self.axis));
        }
        let (beam, cutoff) = (self.beam_width, self.cutoff_angle);
        if !(beam > 0.0 && beam <= cutoff && cutoff <= PI) {
            return Err(format!(
                "beam_width {:.3}° and cutoff_angle {:.3}° must satisfy 0 < beam ≤ cutoff ≤ 180°",
                beam.to_degrees(),
                cutoff.to_degrees()
            ));
        }
        Ok(())
    }

    /// A point whose one "normal" is the axis, emitting within the cutoff
    /// angle of it: the light BVH gives it no importance outside its cone,
    /// where its falloff is zero.
    fn bounds(&self) -> Option<LightBounds> {
        Some(LightBounds {
            bounds: crate::geometry::Bounds3 {
                min: self.position,
                max: self.position,
            },
            power: self.power().element_sum() / 3.0,
            axis: self.axis,
            cos_normals: 1.0,
            cos_emission: self.cutoff_angle.cos(),
        })
    }

    fn is_delta(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spot() -> SpotLight {
        SpotLight {
            position: Vec3::new(0.0, 0.0, 2.0),
            axis: Vec3::NEG_Z,
            intensity: Vec3::new(4.0, 2.0, 1.0),
            beam_width: 15f32.to_radians(),
            cutoff_angle: 20f32.to_radians(),
        }
    }

    #[test]
    fn falloff_is_mitsubas() {
        let s = spot();
        // Mitsuba 3.9.1: 17.5° between a 15° beam and a 20° cutoff gives 0.5.
        assert!((s.falloff(17.5f32.to_radians().cos()) - 0.5).abs() < 1e-4);
        assert_eq!(s.falloff(10f32.to_radians().cos()), 1.0);
        assert_eq!(s.falloff(20.5f32.to_radians().cos()), 0.0);
    }

    #[test]
    fn radiance_is_intensity_times_falloff_over_distance_squared() {
        let s = spot();
        let ctx = LightContext::at(Vec3::new(2.0 * 17.5f32.to_radians().tan(), 0.0, 0.0));
        let sample = s.sample(&ctx, Vec2::ZERO, LightSampling::Area).unwrap();
        let d2 = (s.position - ctx.position).length_squared();
        assert!(
            (sample.radiance - s.intensity * 0.5 / d2)
                .abs()
                .max_element()
                < 1e-4
        );
        assert_eq!(sample.pdf, Density::Delta);
        let outside = LightContext::at(Vec3::new(2.0, 0.0, 0.0));
        assert!(
            s.sample(&outside, Vec2::ZERO, LightSampling::Area)
                .is_none()
        );
    }

    #[test]
    fn power_is_the_integral_of_the_falloff() {
        // A beam as wide as its cutoff is a cone of constant intensity.
        let cone = SpotLight {
            beam_width: 0.3,
            cutoff_angle: 0.3,
            ..spot()
        };
        let expected = cone.intensity * 2.0 * PI * (1.0 - 0.3f32.cos());
        assert!((cone.power() - expected).abs().max_element() < 1e-5);
        // The ramp adds between the two cones' powers.
        let (inner, outer) = (
            2.0 * PI * (1.0 - 15f32.to_radians().cos()),
            2.0 * PI * (1.0 - 20f32.to_radians().cos()),
        );
        let p = spot().power().x / 4.0;
        assert!(p > inner && p < outer, "{inner} < {p} < {outer}");
    }
}
