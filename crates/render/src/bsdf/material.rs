//! A surface's scattering: a BSDF model on the front side, and on the back
//! nothing (one-sided, Mitsuba's default), the same model, or another one
//! (Mitsuba's `twosided` with one or two nested BSDFs). The back side is
//! evaluated by mirroring both directions to the front (z → −z) and asking
//! the model there; directions on opposite sides scatter nothing (no model
//! transmits yet).

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Pdf, SolidAngle};

use super::{Bsdf, BsdfFlags, BsdfSample};
use crate::scene::Rgb;

/// What scatters on the back side.
#[derive(Clone, Debug, PartialEq)]
pub enum Sides {
    /// Nothing: the back is black (one-sided).
    FrontOnly,
    /// The front's model, mirrored (`twosided` around one BSDF).
    Both,
    /// Its own model (`twosided` around two BSDFs: front, then back).
    Back(Bsdf),
}

/// The BSDF of a surface, what the integrators shade with.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    front: Bsdf,
    sides: Sides,
}

impl fmt::Display for Material {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.sides {
            Sides::FrontOnly => write!(f, "one-sided {}", self.front),
            Sides::Both => write!(f, "two-sided {}", self.front),
            Sides::Back(back) => write!(f, "front {}; back {back}", self.front),
        }
    }
}

impl Material {
    /// `front` on the front side, and on the back what `sides` says.
    pub fn new(front: Bsdf, sides: Sides) -> Self {
        Self { front, sides }
    }

    /// A one-sided material.
    pub fn one_sided(front: Bsdf) -> Self {
        Self::new(front, Sides::FrontOnly)
    }

    /// The front side's model.
    pub fn front(&self) -> &Bsdf {
        &self.front
    }

    /// What scatters on the back side.
    pub fn sides(&self) -> &Sides {
        &self.sides
    }

    /// The back side's model, if the back scatters.
    #[inline]
    fn back(&self) -> Option<&Bsdf> {
        match &self.sides {
            Sides::FrontOnly => None,
            Sides::Both => Some(&self.front),
            Sides::Back(back) => Some(back),
        }
    }

    /// The model that scatters between `wo` and `wi` and the directions as
    /// it sees them (mirrored to the front on the back side), or `None` if
    /// the configuration scatters nothing (the back of a one-sided
    /// material, or the two directions on opposite sides).
    #[inline]
    fn oriented(&self, wo: Vec3, wi: Vec3) -> Option<(&Bsdf, Vec3, Vec3)> {
        if wo.z * wi.z <= 0.0 {
            return None;
        }
        if wo.z > 0.0 {
            Some((&self.front, wo, wi))
        } else {
            self.back().map(|bsdf| (bsdf, flip(wo), flip(wi)))
        }
    }

    /// The BSDF value fr(wo, wi) (without the cosine) at texture coordinates `uv`.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        self.oriented(wo, wi)
            .map_or(Rgb::ZERO, |(bsdf, wo, wi)| bsdf.eval(wo, wi, uv))
    }

    /// The density with which [`Material::sample`] returns `wi` given `wo`.
    // Always inlined, for the same reason as `sample_direction`.
    #[inline(always)]
    pub fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        self.oriented(wo, wi)
            .map_or(Pdf::ZERO, |(bsdf, wo, wi)| bsdf.pdf(wo, wi, uv))
    }

    /// [`Material::eval`] and [`Material::pdf`] together, orienting the
    /// directions once (next-event estimation needs both).
    #[inline(always)]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> (Rgb, Pdf<SolidAngle>) {
        self.oriented(wo, wi)
            .map_or((Rgb::ZERO, Pdf::ZERO), |(bsdf, wo, wi)| {
                (bsdf.eval(wo, wi, uv), bsdf.pdf(wo, wi, uv))
            })
    }

    /// Sample an incident direction: pick a lobe with `u_lobe`, then warp `u`.
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2, uv: Vec2) -> Option<BsdfSample> {
        let (wi, pdf) = self.sample_direction(wo, || u_lobe, u, uv)?;
        let weight = self.eval(wo, wi, uv) * (wi.z.abs() / pdf.value());
        Some(BsdfSample { wi, pdf, weight })
    }

    /// [`Material::sample`]'s direction and density, without the weight (for
    /// callers that evaluate the BSDF themselves), with the lobe number drawn
    /// by `lobe` only where the model has a choice.
    // Always inlined: as a call, the path tracer spilled its vertex state
    // around it (every vector register is caller-saved).
    #[inline(always)]
    pub fn sample_direction(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
        uv: Vec2,
    ) -> Option<(Vec3, Pdf<SolidAngle>)> {
        let (_, side, _, front_wi) = self.sample_front(wo, lobe, u, uv)?;
        let wi = z_times(front_wi, side);
        let pdf = self.pdf(wo, wi, uv);
        pdf.is_positive().then_some((wi, pdf))
    }

    /// [`Material::sample_direction`] with fr(wo, wi) as well, both taken on
    /// the front where the sample is drawn: no second orientation.
    #[inline(always)]
    pub fn sample_eval(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
        uv: Vec2,
    ) -> Option<(Vec3, Pdf<SolidAngle>, Rgb)> {
        let (bsdf, side, front_wo, front_wi) = self.sample_front(wo, lobe, u, uv)?;
        // `oriented`'s test (the factors ±1 leave the product's magnitude and
        // sign alone); past it, `oriented` would return these front directions.
        if front_wo.z * front_wi.z <= 0.0 {
            return None;
        }
        let wi = z_times(front_wi, side);
        let pdf = bsdf.pdf(front_wo, front_wi, uv);
        let f = bsdf.eval(front_wo, front_wi, uv);
        pdf.is_positive().then_some((wi, pdf, f))
    }

    /// The sampling on the side of `wo`: its model, the side as a factor ±1
    /// of z, and `wo` and the sampled `wi` mirrored to the front by it.
    #[inline(always)]
    fn sample_front(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
        uv: Vec2,
    ) -> Option<(&Bsdf, f32, Vec3, Vec3)> {
        // The side as a factor ±1 of z (exact), not a select of vectors.
        let (bsdf, side) = if wo.z > 0.0 {
            (&self.front, 1.0)
        } else if wo.z < 0.0 {
            (self.back()?, -1.0)
        } else {
            return None;
        };
        let front_wo = z_times(wo, side);
        let front_wi = bsdf.sample(front_wo, lobe, u, uv);
        Some((bsdf, side, front_wo, front_wi))
    }

    /// Whether fr, the pdf or the sampling read the directions' azimuths
    /// ([`Bsdf::depends_on_azimuth`] of either side).
    #[inline]
    pub fn depends_on_azimuth(&self) -> bool {
        self.front.depends_on_azimuth() || self.back().is_some_and(Bsdf::depends_on_azimuth)
    }

    /// The front side's [`Bsdf::albedo`].
    pub fn albedo(&self, uv: Vec2) -> Rgb {
        self.front.albedo(uv)
    }

    /// The lobes of both sides.
    pub fn flags(&self) -> BsdfFlags {
        let back = self.back().map_or(BsdfFlags::NONE, Bsdf::flags);
        self.front.flags().union(back)
    }

    /// Whether the back face scatters.
    pub fn is_two_sided(&self) -> bool {
        self.back().is_some()
    }

    /// Both models' [`Bsdf::check`].
    pub fn check(&self) -> Result<(), String> {
        self.front.check()?;
        match &self.sides {
            Sides::Back(back) => back.check(),
            Sides::FrontOnly | Sides::Both => Ok(()),
        }
    }
}

#[inline]
fn flip(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

/// `w` with its z multiplied by `factor`.
#[inline]
fn z_times(w: Vec3, factor: f32) -> Vec3 {
    Vec3::new(w.x, w.y, w.z * factor)
}
