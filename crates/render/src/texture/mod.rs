//! Textures: spatially varying parameters of BSDFs and emitters, evaluated
//! at a surface point's uv. A closed set, one file per kind as they come
//! (constant now; bitmap and checkerboard are the next). Every BSDF parameter
//! that Mitsuba lets vary (reflectance, roughness, …) is a [`Texture`], so
//! that a new texture kind reaches every material at once.
//!
//! Evaluation is plain data in and out, with no allocation and no hidden
//! state, as a batch kernel over many points would need.

use std::fmt;

use glam::Vec2;

use crate::scene::Rgb;

/// A parameter of type `T` (an [`crate::scene::Rgb`] colour or an `f32`)
/// that may vary over a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Texture<T> {
    /// The same value everywhere.
    Constant(T),
}

impl<T: Copy> Texture<T> {
    /// The value at texture coordinates `uv`.
    #[inline(always)]
    pub fn eval(&self, _uv: Vec2) -> T {
        match self {
            Self::Constant(value) => *value,
        }
    }

    /// The value, if it is the same everywhere.
    #[inline]
    pub fn constant(&self) -> Option<T> {
        match self {
            Self::Constant(value) => Some(*value),
        }
    }

    /// Whether `check` holds for every value the texture takes; `check`
    /// returns why a value is wrong.
    pub fn check(&self, check: impl Fn(T) -> Result<(), String>) -> Result<(), String> {
        match self {
            Self::Constant(value) => check(*value),
        }
    }
}

impl fmt::Display for Texture<Rgb> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Constant(c) => write!(f, "({:.4}, {:.4}, {:.4})", c.x, c.y, c.z),
        }
    }
}

impl<T> From<T> for Texture<T> {
    fn from(value: T) -> Self {
        Self::Constant(value)
    }
}
