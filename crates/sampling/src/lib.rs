//! The estimator toolbox of mcrender.
//!
//! Everything a Monte Carlo estimator of an integral needs, and nothing about
//! scenes: reproducible random streams ([`rng`]) and the samplers built on them
//! ([`sampler`]: independent, stratified, Owen-scrambled Sobol), warps from the unit square to
//! the domains of light transport together with their densities ([`warp`]),
//! densities that carry their measure ([`pdf`]), discrete and piecewise-constant
//! distributions ([`distribution`]), multiple-importance-sampling weights
//! ([`mis`]), running statistics ([`stats`]) and the goodness-of-fit tests that
//! prove a warp samples the density it claims ([`gof`]).
//!
//! Conventions: directions are unit [`glam::Vec3`]s in a local frame whose `z`
//! axis is the normal (see [`frame::Frame`]); points of the unit square are
//! [`glam::Vec2`]s in `[0, 1)²`; every `sample_*` warp has its density next to
//! it as a `*_pdf` function, and an `invert_*` function where the map is
//! invertible.

pub mod distribution;
pub mod frame;
pub mod gof;
pub mod mis;
pub mod names;
pub mod pdf;
pub mod rng;
pub mod sampler;
pub mod stats;
pub mod warp;

/// The largest f32 below 1: where a uniform number in [0, 1) is clamped
/// after arithmetic that could round it up to 1.
pub const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

pub use frame::Frame;
pub use glam::{Vec2, Vec3};
pub use pdf::{Area, Density, Discrete, Pdf, SolidAngle};
pub use rng::SampleStream;
pub use sampler::{PixelSample, Sampler, SamplerKind};
