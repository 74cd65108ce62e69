//! Integrators: estimators of the radiance arriving at the camera along a ray
//! (and ambient occlusion, the lecture's first estimator).
//! A closed set, dispatched by `match`. Each works on a [`Batch`] (what every
//! integrator shares: the pixels, their camera rays, first hits and
//! estimates) with queues of its own ([`Scratch`]).

mod ao;
mod batch;
mod debug;
pub mod dimensions;
mod direct;
mod directions;
mod path;
mod queues;
mod ris;

pub use ao::AoSettings;
pub use batch::Batch;
pub use direct::{DirectSettings, LightAllocation, Strategy};
pub use directions::DirectionSampler;
pub use path::PathSettings;
pub use ris::{RisSettings, RisSource};

use crate::scene::{IntegratorDescription, IntegratorKind, Rgb};
use crate::world::World;

/// A radiance estimate and the number of rays it traced.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Estimate {
    /// The radiance estimate.
    pub radiance: Rgb,
    /// Rays traced (camera, shadow and bounce rays).
    pub rays: u32,
}

/// The closed set of integrators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Direct lighting with a selectable estimator.
    Direct(DirectSettings),
    /// Path tracing with next-event estimation and MIS (Mitsuba's `path`).
    Path(PathSettings),
    /// Debug: the material albedo at the first hit.
    Albedo,
    /// Debug: the shading normal at the first hit as `n · 0.5 + 0.5`.
    Normals,
    /// Ambient occlusion at the first hit.
    Ao(AoSettings),
}

impl Integrator {
    /// The integrator a scene description asks for. For `direct` without our
    /// `strategy` parameter, Mitsuba's sample counts decide: light and BSDF
    /// samples → `mis`, only light samples → `light-solid-angle`, only BSDF
    /// samples → `bsdf`. Errors name an unknown strategy.
    pub fn new(description: &IntegratorDescription) -> Result<Self, String> {
        Ok(match description.kind {
            IntegratorKind::Path => Self::Path(PathSettings {
                hide_emitters: description.hide_emitters,
                ..PathSettings::new(description.max_depth, description.rr_depth)
            }),
            IntegratorKind::Direct => {
                let (lights, bsdfs) = (description.emitter_samples, description.bsdf_samples);
                let strategy = match &description.strategy {
                    Some(name) => Strategy::parse(name)?,
                    None if lights > 0 && bsdfs == 0 => Strategy::LightSolidAngle,
                    None if lights == 0 && bsdfs > 0 => Strategy::Bsdf,
                    None => Strategy::Mis,
                };
                Self::Direct(DirectSettings {
                    strategy,
                    light_samples: lights,
                    bsdf_samples: bsdfs,
                    hide_emitters: description.hide_emitters,
                    ..DirectSettings::default()
                })
            }
            IntegratorKind::Albedo => Self::Albedo,
            IntegratorKind::Normals => Self::Normals,
            IntegratorKind::Ao => {
                let settings = AoSettings {
                    sampler: match &description.strategy {
                        Some(name) => AoSettings::parse_sampler(name)?,
                        None => DirectionSampler::Cosine,
                    },
                    distance: description.ao_distance,
                    samples: description.ao_samples,
                };
                settings.check()?;
                Self::Ao(settings)
            }
        })
    }

    /// Estimate the radiance along each camera ray of `batch` (one sample of
    /// every pixel of a tile, camera rays traced: [`Batch::trace_camera_rays`]),
    /// into [`Batch::estimates`], queueing the rays an estimate waits on in
    /// `scratch` (kept across passes) and tracing them in batches, one per
    /// kind and path vertex. Each estimate counts its camera ray.
    pub fn estimate_batch(&self, world: &World, batch: &mut Batch, scratch: &mut Scratch) {
        match self {
            Self::Direct(settings) => {
                direct::estimate_batch(settings, world, batch, scratch.direct())
            }
            Self::Path(settings) => path::estimate_batch(settings, world, batch, scratch.path()),
            Self::Albedo => debug::albedo(world, batch),
            Self::Normals => debug::normals(batch),
            Self::Ao(settings) => ao::estimate_batch(settings, world, batch, scratch.ao()),
        }
    }
}

/// The queues an integrator keeps between the passes of a tile, so that
/// after the first pass nothing allocates. Starts empty; each integrator
/// makes its own on first use.
#[derive(Default)]
pub enum Scratch {
    /// Nothing yet (or an integrator without queues).
    #[default]
    Empty,
    /// The direct integrator's.
    Direct(direct::Queues),
    /// The path tracer's.
    Path(path::Queues),
    /// Ambient occlusion's.
    Ao(ao::Queues),
}

impl Scratch {
    /// The direct integrator's queues, made if another's were here.
    fn direct(&mut self) -> &mut direct::Queues {
        if !matches!(self, Self::Direct(_)) {
            *self = Self::Direct(direct::Queues::default());
        }
        match self {
            Self::Direct(queues) => queues,
            _ => unreachable!("made above"),
        }
    }

    /// Ambient occlusion's queues, made if another's were here.
    fn ao(&mut self) -> &mut ao::Queues {
        if !matches!(self, Self::Ao(_)) {
            *self = Self::Ao(ao::Queues::default());
        }
        match self {
            Self::Ao(queues) => queues,
            _ => unreachable!("made above"),
        }
    }

    /// The path tracer's queues, made if another's were here.
    fn path(&mut self) -> &mut path::Queues {
        if !matches!(self, Self::Path(_)) {
            *self = Self::Path(path::Queues::default());
        }
        match self {
            Self::Path(queues) => queues,
            _ => unreachable!("made above"),
        }
    }
}
