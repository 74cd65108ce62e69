//! A surface's scattering: a BSDF model on the front side, and on the back
//! nothing (one-sided, Mitsuba's default), the same model, or another one
//! (Mitsuba's `twosided` with one or two nested BSDFs), or — for models
//! that transmit (dielectrics) — the model's own two sides. The back side of
//! a reflector is evaluated by mirroring both directions to the front
//! (z → −z) and asking the model there; directions on opposite sides of a
//! reflector scatter nothing.
//!
//! Sampling returns what a lobe drew ([`Scattered`]): a direction of the
//! continuous lobes with its density and value, or a delta lobe's direction
//! with its weight, which integrators treat as [`sampling::pdf::Density::Delta`].

use std::fmt;

use glam::{Vec2, Vec3};
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::{Bsdf, BsdfFlags, BsdfSample, DeltaSample, Sampled};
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
    /// The model's own back (it transmits: `wo.z < 0` is its inside, and
    /// directions on opposite sides are its transmission).
    Own,
}

/// What a material's sampling drew, in the local frame of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scattered {
    /// A direction of the continuous lobes: its density (the mixture pdf
    /// [`Material::pdf`]) and fr there (without the cosine).
    Continuous {
        /// The incident direction.
        wi: Vec3,
        /// Its density.
        pdf: Pdf<SolidAngle>,
        /// fr(wo, wi).
        f: Rgb,
    },
    /// A direction of a delta lobe, with its weight.
    Delta(DeltaSample),
}

impl Scattered {
    /// The direction.
    #[inline]
    pub fn wi(&self) -> Vec3 {
        match self {
            Self::Continuous { wi, .. } => *wi,
            Self::Delta(delta) => delta.wi,
        }
    }
}

/// The BSDF of a surface, what the integrators shade with.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    front: Bsdf,
    sides: Sides,
    /// The lobes of both sides.
    flags: BsdfFlags,
    /// Whether either side's model reads azimuths.
    depends_on_azimuth: bool,
}

impl fmt::Display for Material {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.sides {
            Sides::FrontOnly => write!(f, "one-sided {}", self.front),
            Sides::Both => write!(f, "two-sided {}", self.front),
            Sides::Back(back) => write!(f, "front {}; back {back}", self.front),
            Sides::Own => self.front.fmt(f),
        }
    }
}

impl Material {
    /// `front` on the front side, and on the back what `sides` says
    /// ([`Material::check`] refuses a reflector with [`Sides::Own`] and a
    /// transmitter with any other).
    pub fn new(front: Bsdf, sides: Sides) -> Self {
        let back = match &sides {
            Sides::Back(back) => back.flags(),
            Sides::FrontOnly | Sides::Both | Sides::Own => BsdfFlags::NONE,
        };
        let flags = front.flags().union(back);
        let depends_on_azimuth = front.depends_on_azimuth()
            || matches!(&sides, Sides::Back(back) if back.depends_on_azimuth());
        Self {
            front,
            sides,
            flags,
            depends_on_azimuth,
        }
    }

    /// A material as Mitsuba makes a bare `<bsdf>`: a reflector one-sided
    /// (black from the back), a transmitter with its own two sides.
    pub fn one_sided(front: Bsdf) -> Self {
        let sides = if front.flags().has_transmission() {
            Sides::Own
        } else {
            Sides::FrontOnly
        };
        Self::new(front, sides)
    }

    /// The front side's model.
    pub fn front(&self) -> &Bsdf {
        &self.front
    }

    /// What scatters on the back side.
    pub fn sides(&self) -> &Sides {
        &self.sides
    }

    /// The model and the factor ±1 of z that brings `wo` on the back side to
    /// where the model sees it, if the back scatters.
    #[inline]
    fn back(&self) -> Option<(&Bsdf, f32)> {
        match &self.sides {
            Sides::FrontOnly => None,
            Sides::Both => Some((&self.front, -1.0)),
            Sides::Back(back) => Some((back, -1.0)),
            Sides::Own => Some((&self.front, 1.0)),
        }
    }

    /// The model that scatters between `wo` and `wi` and the directions as
    /// it sees them (mirrored to the front on the back side of a
    /// reflector), or `None` if the configuration scatters nothing (the
    /// back of a one-sided material, or the two directions on opposite
    /// sides of a reflector).
    #[inline]
    fn oriented(&self, wo: Vec3, wi: Vec3) -> Option<(&Bsdf, Vec3, Vec3)> {
        if wo.z * wi.z <= 0.0 {
            return self.transmitted(wo, wi);
        }
        if wo.z > 0.0 {
            Some((&self.front, wo, wi))
        } else {
            self.back()
                .map(|(bsdf, side)| (bsdf, z_times(wo, side), z_times(wi, side)))
        }
    }

    /// [`Material::oriented`] for directions on opposite sides: only a
    /// transmitter scatters them. Out of line: reflectors in front of their
    /// lights rarely come here.
    #[inline(never)]
    fn transmitted(&self, wo: Vec3, wi: Vec3) -> Option<(&Bsdf, Vec3, Vec3)> {
        match self.sides {
            Sides::Own => Some((&self.front, wo, wi)),
            Sides::FrontOnly | Sides::Both | Sides::Back(_) => None,
        }
    }

    /// The BSDF value fr(wo, wi) of the continuous lobes (without the
    /// cosine) at texture coordinates `uv`.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Rgb {
        match self.oriented(wo, wi) {
            Some((bsdf, wo, wi)) => bsdf.eval(wo, wi, uv),
            None => Rgb::ZERO,
        }
    }

    /// The density with which [`Material::sample`] returns `wi` given `wo`
    /// from the continuous lobes.
    // Always inlined, for the same reason as `sample_eval`.
    #[inline(always)]
    pub fn pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> Pdf<SolidAngle> {
        match self.oriented(wo, wi) {
            Some((bsdf, wo, wi)) => bsdf.pdf(wo, wi, uv),
            None => Pdf::ZERO,
        }
    }

    /// [`Material::eval`] and [`Material::pdf`] together, orienting the
    /// directions once (next-event estimation needs both).
    #[inline(always)]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3, uv: Vec2) -> (Rgb, Pdf<SolidAngle>) {
        match self.oriented(wo, wi) {
            Some((bsdf, wo, wi)) => (bsdf.eval(wo, wi, uv), bsdf.pdf(wo, wi, uv)),
            None => (Rgb::ZERO, Pdf::ZERO),
        }
    }

    /// Sample an incident direction: pick a lobe with `u_lobe`, then warp
    /// `u`; the sample's weight is `f |cos θi| / pdf` (a delta lobe's own).
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2, uv: Vec2) -> Option<BsdfSample> {
        Some(match self.sample_eval(wo, || u_lobe, u, uv)? {
            Scattered::Continuous { wi, pdf, f } => BsdfSample {
                wi,
                pdf: Density::Continuous(pdf),
                weight: f * (wi.z.abs() / pdf.value()),
            },
            Scattered::Delta(delta) => BsdfSample {
                wi: delta.wi,
                pdf: Density::Delta,
                weight: delta.weight,
            },
        })
    }

    /// A direction from the lobe the number `lobe` picks (drawn only where
    /// the model has a choice) and `u`: of a continuous lobe with its density
    /// and fr, both taken on the side where the sample is drawn (no second
    /// orientation), or of a delta lobe with its weight; `None` where
    /// nothing scatters (the back of a one-sided material, a sample that
    /// left the side a reflector reflects to, a zero density).
    // Always inlined: as a call, the path tracer spilled its vertex state
    // around it (every vector register is caller-saved).
    #[inline(always)]
    pub fn sample_eval(
        &self,
        wo: Vec3,
        lobe: impl FnOnce() -> f32,
        u: Vec2,
        uv: Vec2,
    ) -> Option<Scattered> {
        // The side as a factor ±1 of z (exact), not a select of vectors.
        let (bsdf, side) = if wo.z > 0.0 {
            (&self.front, 1.0)
        } else if wo.z < 0.0 {
            self.back()?
        } else {
            return None;
        };
        let front_wo = z_times(wo, side);
        match bsdf.sample(front_wo, lobe, u, uv)? {
            Sampled::Continuous(front_wi) => {
                // `oriented`'s test (the factors ±1 leave the product's
                // magnitude and sign alone); past it, `oriented` would
                // return these front directions.
                if front_wo.z * front_wi.z <= 0.0 && !matches!(self.sides, Sides::Own) {
                    return None;
                }
                let wi = z_times(front_wi, side);
                let pdf = bsdf.pdf(front_wo, front_wi, uv);
                let f = bsdf.eval(front_wo, front_wi, uv);
                pdf.is_positive()
                    .then_some(Scattered::Continuous { wi, pdf, f })
            }
            Sampled::Delta(delta) => Some(Scattered::Delta(DeltaSample {
                wi: z_times(delta.wi, side),
                ..delta
            })),
        }
    }

    /// Whether fr, the pdf or the sampling read the directions' azimuths
    /// ([`Bsdf::depends_on_azimuth`] of either side).
    #[inline]
    pub fn depends_on_azimuth(&self) -> bool {
        self.depends_on_azimuth
    }

    /// The front side's [`Bsdf::albedo`].
    pub fn albedo(&self, uv: Vec2) -> Rgb {
        self.front.albedo(uv)
    }

    /// The lobes of both sides.
    #[inline]
    pub fn flags(&self) -> BsdfFlags {
        self.flags
    }

    /// Whether every lobe is a delta: light sampling, which evaluates the
    /// continuous lobes, can add nothing here.
    #[inline]
    pub fn is_delta_only(&self) -> bool {
        self.flags.is_delta_only()
    }

    /// Whether the back face scatters.
    pub fn is_two_sided(&self) -> bool {
        self.back().is_some()
    }

    /// Both models' [`Bsdf::check`], and the sides: a model that transmits
    /// sees its own two sides (Mitsuba's `twosided` refuses transmitters
    /// too), one that only reflects cannot.
    pub fn check(&self) -> Result<(), String> {
        self.front.check()?;
        let transmits = self.front.flags().has_transmission();
        match &self.sides {
            Sides::Own if !transmits => Err(format!(
                "{} does not transmit: it has no inside of its own",
                self.front.name()
            )),
            Sides::FrontOnly | Sides::Both | Sides::Back(_) if transmits => Err(format!(
                "{} transmits: it cannot be two-sided (it has an inside)",
                self.front.name()
            )),
            Sides::Back(back) if back.flags().has_transmission() => Err(format!(
                "{} transmits: it cannot be the back of a two-sided material",
                back.name()
            )),
            Sides::Back(back) => back.check(),
            Sides::FrontOnly | Sides::Both | Sides::Own => Ok(()),
        }
    }
}

/// `w` with its z multiplied by `factor`.
#[inline]
fn z_times(w: Vec3, factor: f32) -> Vec3 {
    Vec3::new(w.x, w.y, w.z * factor)
}
