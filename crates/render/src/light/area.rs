//! Area lights (Mitsuba's `area` emitter on a shape): one-sided, uniform
//! radiance from the front face, sampled through the shape by area (with the
//! change of domain to solid angle) or by the solid angle it subtends.

use std::f32::consts::PI;
use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle, area_to_solid_angle};

use super::{
    Emitter, LightBounds, LightContext, LightPoint, LightSample, LightSampling,
    SOLID_ANGLE_THRESHOLD, rgb,
};
use crate::scene::Rgb;
use crate::scene::validate::check_emission;
use crate::shape::{Shape, ShapeSample, ShapeSampler};

/// A one-sided area emitter of uniform radiance, with what sampling it from
/// any shading point shares computed once: the shape's sampling set-up, and
/// for [`LightSampling::Auto`] the centroid and area-weighted normal of
/// polygons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    sampler: ShapeSampler,
    radiance: Rgb,
    flipped: bool,
    /// The factor of `n̂ · wi` that gives the emitting face's cosine
    /// `−n̂_front · wi`: 1 if `flipped`, else −1 (chosen once, not per sample).
    cos_sign: f32,
    /// Centroid and `area · n̂` of a polygon (unused zeros for spheres and
    /// disks): [`AreaLight::approximate_solid_angle`].
    centroid: Vec3,
    area_normal: Vec3,
}

impl AreaLight {
    /// The light `shape` emitting `radiance` from its front face (the back
    /// face if `flipped`, Mitsuba's `flip_normals`).
    pub fn new(shape: Shape, radiance: Rgb, flipped: bool) -> Self {
        let (centroid, area_normal) = shape
            .centroid_and_area_normal()
            .unwrap_or((Vec3::ZERO, Vec3::ZERO));
        Self {
            sampler: ShapeSampler::new(shape),
            radiance,
            flipped,
            cos_sign: if flipped { 1.0 } else { -1.0 },
            centroid,
            area_normal,
        }
    }

    /// Its surface.
    pub fn shape(&self) -> &Shape {
        self.sampler.shape()
    }

    /// Emitted radiance (front face only).
    pub fn radiance(&self) -> Rgb {
        self.radiance
    }

    /// Whether the surface's front is flipped.
    pub fn flipped(&self) -> bool {
        self.flipped
    }

    /// The solid angle of a polygon seen from `p`, approximated by its area
    /// projected at its centroid, `A |cos θq| / d²` (capped at 2π); polygons
    /// only (`resolve` settles spheres and disks without it).
    fn approximate_solid_angle(&self, p: Vec3) -> f32 {
        let to = self.centroid - p;
        let d2 = to.length_squared();
        (self.area_normal.dot(to).abs() / (d2 * d2.sqrt())).min(std::f32::consts::TAU)
    }

    /// The technique actually used from `p` for `technique`: `Auto` resolved.
    #[inline]
    fn resolve(&self, technique: LightSampling, p: Vec3) -> LightSampling {
        match technique {
            LightSampling::Auto => match self.shape() {
                Shape::Sphere(_) => LightSampling::SolidAngle,
                Shape::Disk(_) | Shape::Cylinder(_) => LightSampling::Area,
                _ if self.approximate_solid_angle(p) > SOLID_ANGLE_THRESHOLD => {
                    LightSampling::SolidAngle
                }
                _ => LightSampling::Area,
            },
            other => other,
        }
    }
}

impl fmt::Display for AreaLight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "area on a {}{}, area {:.4}, radiance {}",
            self.shape().kind_name(),
            if self.flipped { " (flipped)" } else { "" },
            self.shape().area(),
            rgb(self.radiance)
        )
    }
}

impl Emitter for AreaLight {
    const NAME: &'static str = "area";

    #[inline]
    fn sample(&self, ctx: &LightContext, u: Vec2, technique: LightSampling) -> Option<LightSample> {
        let p = ctx.position;
        let (point, normal, pdf) = match self.resolve(technique, p) {
            LightSampling::SolidAngle => match self.sampler.sample_solid_angle(p, u)? {
                ShapeSample::SolidAngle(s) => (s.position, s.normal, Some(s.pdf)),
                ShapeSample::Area(s) => (s.position, s.normal, None),
            },
            LightSampling::Area | LightSampling::Auto => {
                let s = self.sampler.sample_area(u);
                (s.position, s.normal, None)
            }
        };
        let to = point - p;
        let d2 = to.length_squared();
        if d2 == 0.0 {
            return None;
        }
        let distance = d2.sqrt();
        let wi = to / distance;
        // −n̂·wi with n̂ the emitting face's normal, the flip as a factor ±1 of
        // the product (exact; a flipped vector was a vector select).
        let cos_q = normal.dot(wi) * self.cos_sign;
        let pdf = pdf.unwrap_or_else(|| area_to_solid_angle(self.sampler.area_pdf(), d2, cos_q));
        if !pdf.is_positive() {
            return None;
        }
        // One-sided: only the front face emits.
        let radiance = if cos_q > 0.0 {
            self.radiance
        } else {
            Rgb::ZERO
        };
        Some(LightSample {
            wi,
            distance,
            radiance,
            pdf: Density::Continuous(pdf),
        })
    }

    /// The solid-angle density of the technique from `ctx`, or the area
    /// density at `point` converted to solid angle.
    #[inline]
    fn pdf(
        &self,
        ctx: &LightContext,
        _wi: Vec3,
        point: Option<&LightPoint>,
        technique: LightSampling,
    ) -> Pdf<SolidAngle> {
        let Some(q) = point else {
            return Pdf::ZERO;
        };
        let p = ctx.position;
        if self.resolve(technique, p) == LightSampling::SolidAngle
            && let Some(pdf) = self.sampler.solid_angle_pdf(p)
        {
            return pdf;
        }
        let to = q.position - p;
        let d2 = to.length_squared();
        let cos_q = q.normal.dot(to) / d2.sqrt();
        area_to_solid_angle(self.sampler.area_pdf(), d2, cos_q)
    }

    /// π · area · L (one-sided Lambertian emission).
    fn power(&self) -> Rgb {
        self.radiance * (PI * self.shape().area())
    }

    fn check(&self) -> Result<(), String> {
        check_emission(self.radiance, "emitted radiance")
    }

    /// The radiance towards `w` from the front face.
    #[inline]
    fn emitted(&self, point: &LightPoint, w: Vec3) -> Rgb {
        if point.normal.dot(w) > 0.0 {
            self.radiance
        } else {
            Rgb::ZERO
        }
    }

    fn area(&self) -> Option<f32> {
        Some(self.shape().area())
    }

    /// The shape's box; a flat shape's emitting normal (the back one if
    /// flipped) as the axis, any direction for a sphere; Lambertian, so each
    /// point emits over the hemisphere of its normal.
    fn bounds(&self) -> Option<LightBounds> {
        let (axis, cos_normals) = match self.shape().flat_normal() {
            Some(n) => (-self.cos_sign * n, 1.0),
            None => (Vec3::Z, -1.0),
        };
        Some(LightBounds {
            bounds: self.shape().bounds(),
            power: self.power().element_sum() / 3.0,
            axis,
            cos_normals,
            cos_emission: 0.0,
        })
    }
}
