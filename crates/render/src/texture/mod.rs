//! Textures: spatially varying parameters of BSDFs, evaluated at a surface
//! point's uv. A closed set, one file per kind: a constant, a bitmap
//! ([`Bitmap`], Mitsuba's `bitmap`) and a checkerboard ([`Checkerboard`],
//! Mitsuba's `checkerboard`). Every BSDF parameter that Mitsuba lets vary
//! (reflectance, roughness, opacity, …) is a [`Texture`], so that a new
//! texture kind reaches every material at once.
//!
//! A texture is of colours ([`Rgb`]) or of numbers (`f32`: roughness,
//! opacity); the [`Texel`] trait says how a kind's stored values read as
//! either (a colour bitmap read as a number is its luminance, as Mitsuba's
//! `eval_1`). Evaluation is plain data in and out, with no allocation and no
//! hidden state, as a batch kernel over many points would need; bitmaps and
//! checkerboards sit behind an [`Arc`], so that the enum stays two words and
//! textures that name the same file share its texels.

mod bitmap;
mod checkerboard;

use std::fmt;
use std::ops::{Add, Mul};
use std::sync::Arc;

use glam::{Mat4, Vec2};

pub use bitmap::{Bitmap, FilterType, Texels, WrapMode};
pub use checkerboard::Checkerboard;

use crate::scene::Rgb;

/// A parameter of type `T` (an [`Rgb`] colour or an `f32`) that may vary
/// over a surface.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture<T> {
    /// The same value everywhere.
    Constant(T),
    /// An image (Mitsuba's `bitmap`).
    Bitmap(Arc<Bitmap>),
    /// Two values in a checkerboard pattern (Mitsuba's `checkerboard`).
    Checkerboard(Arc<Checkerboard<T>>),
}

/// A texture's value type: how the kinds that store something else read as
/// it.
pub trait Texel:
    Copy + PartialEq + fmt::Debug + Add<Output = Self> + Mul<f32, Output = Self>
{
    /// The value of the colour `rgb` (a number reads its luminance).
    fn from_rgb(rgb: Rgb) -> Self;
    /// The value of the grey `value`.
    fn from_grey(value: f32) -> Self;
    /// Whether a checkerboard of this type shows `color0` where the two
    /// coordinates' halves agree (else where they differ): Mitsuba 3's
    /// `eval` (colours) and `eval_1` (numbers) disagree on it, and a scene
    /// renders as Mitsuba renders it.
    const CHECKER_SAME_IS_COLOR0: bool;
}

impl Texel for Rgb {
    #[inline]
    fn from_rgb(rgb: Rgb) -> Self {
        rgb
    }
    #[inline]
    fn from_grey(value: f32) -> Self {
        Rgb::splat(value)
    }
    const CHECKER_SAME_IS_COLOR0: bool = true;
}

impl Texel for f32 {
    #[inline]
    fn from_rgb(rgb: Rgb) -> Self {
        luminance(rgb)
    }
    #[inline]
    fn from_grey(value: f32) -> Self {
        value
    }
    const CHECKER_SAME_IS_COLOR0: bool = false;
}

/// The luminance of a linear Rec. 709 colour (Mitsuba's `luminance`, the Y
/// row of the sRGB-to-XYZ matrix).
#[inline]
pub fn luminance(c: Rgb) -> f32 {
    0.212_671 * c.x + 0.715_160 * c.y + 0.072_169 * c.z
}

impl<T: Texel> Texture<T> {
    /// The value at texture coordinates `uv`.
    #[inline(always)]
    pub fn eval(&self, uv: Vec2) -> T {
        match self {
            Self::Constant(value) => *value,
            Self::Bitmap(bitmap) => bitmap.eval(uv),
            Self::Checkerboard(board) => board.eval(uv),
        }
    }

    /// The value, if it is the same everywhere.
    #[inline]
    pub fn constant(&self) -> Option<T> {
        match self {
            Self::Constant(value) => Some(*value),
            Self::Bitmap(_) | Self::Checkerboard(_) => None,
        }
    }

    /// Whether `check` holds for every value the texture takes; `check`
    /// returns why a value is wrong. A bitmap is checked at its smallest and
    /// largest value per channel (a check of ranges, which is what BSDFs ask).
    pub fn check(&self, check: impl Fn(T) -> Result<(), String>) -> Result<(), String> {
        match self {
            Self::Constant(value) => check(*value),
            Self::Bitmap(bitmap) => {
                let (low, high) = bitmap.texels().range();
                check(T::from_rgb(low)).and_then(|()| check(T::from_rgb(high)))
            }
            Self::Checkerboard(board) => check(board.color0).and_then(|()| check(board.color1)),
        }
    }
}

impl Texture<Rgb> {
    /// The mean over channels of the texture's mean value (Mitsuba's
    /// `Texture::mean`, which plastic's lobe choice reads): of the texels
    /// for a bitmap, of the two colours for a checkerboard.
    pub fn mean(&self) -> f32 {
        let c = match self {
            Self::Constant(value) => *value,
            Self::Bitmap(bitmap) => bitmap.texels().mean(),
            Self::Checkerboard(board) => (board.color0 + board.color1) * 0.5,
        };
        (c.x + c.y + c.z) / 3.0
    }
}

impl fmt::Display for Texture<Rgb> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Constant(c) => write!(f, "({:.4}, {:.4}, {:.4})", c.x, c.y, c.z),
            Self::Bitmap(bitmap) => bitmap.fmt(f),
            Self::Checkerboard(board) => board.fmt(f),
        }
    }
}

impl fmt::Display for Texture<f32> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Constant(value) => write!(f, "{value:.4}"),
            Self::Bitmap(bitmap) => bitmap.fmt(f),
            Self::Checkerboard(board) => board.fmt(f),
        }
    }
}

impl<T> From<T> for Texture<T> {
    fn from(value: T) -> Self {
        Self::Constant(value)
    }
}

/// Mitsuba's `to_uv`: an affine map of the plane applied to a surface's uv
/// before a texture reads it, `uv' = A uv + b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Rows of the 2 × 3 matrix `[A | b]`.
    pub rows: [[f32; 3]; 2],
}

impl UvTransform {
    /// The identity.
    pub const IDENTITY: Self = Self {
        rows: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
    };

    /// The plane map of a 4 × 4 scene transform: its x and y rows and
    /// columns and its translation (Mitsuba's `Transform4f::extract`, which
    /// drops the z row and column).
    pub fn from_mat4(m: &Mat4) -> Self {
        let r = |i: usize| [m.col(0)[i], m.col(1)[i], m.col(3)[i]];
        Self { rows: [r(0), r(1)] }
    }

    /// `uv` mapped.
    #[inline]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [a, b] = self.rows;
        Vec2::new(
            a[0] * uv.x + a[1] * uv.y + a[2],
            b[0] * uv.x + b[1] * uv.y + b[2],
        )
    }

    /// Whether the map is the identity.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }
}

impl fmt::Display for UvTransform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b] = self.rows;
        write!(
            f,
            "to_uv [{} {} {}; {} {} {}]",
            a[0], a[1], a[2], b[0], b[1], b[2]
        )
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    #[test]
    fn to_uv_of_a_scene_transform_keeps_x_y_and_translation() {
        let m = Mat4::from_translation(Vec3::new(0.5, -2.0, 7.0))
            * Mat4::from_scale(Vec3::new(2.0, 3.0, 4.0));
        let t = UvTransform::from_mat4(&m);
        assert_eq!(t.rows, [[2.0, 0.0, 0.5], [0.0, 3.0, -2.0]]);
        assert_eq!(t.apply(Vec2::new(1.0, 1.0)), Vec2::new(2.5, 1.0));
        assert!(UvTransform::from_mat4(&Mat4::IDENTITY).is_identity());
    }

    #[test]
    fn luminance_of_white_is_one_and_numbers_read_colours_by_it() {
        assert!((luminance(Rgb::ONE) - 1.0).abs() < 1e-6);
        assert_eq!(f32::from_rgb(Rgb::new(1.0, 0.0, 0.0)), 0.212_671);
        assert_eq!(Rgb::from_grey(0.25), Rgb::splat(0.25));
    }
}
