//! Mitsuba's `checkerboard` texture: two values alternating over the unit
//! squares of `to_uv · uv`, each square split in four (Mitsuba 3,
//! `src/textures/checkerboard.cpp`): with `(a, b)` the fractional parts of
//! the mapped uv, a point shows `color0` where `a > ½` and `b > ½` agree and
//! `color1` where they differ — for colours; Mitsuba's scalar lookup
//! (`eval_1`, which roughness and opacity read) swaps the two, and so does
//! this one ([`super::Texel::CHECKER_SAME_IS_COLOR0`]).

use std::fmt;

use glam::Vec2;

use super::{Texel, UvTransform};

/// A checkerboard of two values.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkerboard<T> {
    /// The value where the halves agree (Mitsuba's default 0.4).
    pub color0: T,
    /// The value where they differ (Mitsuba's default 0.2).
    pub color1: T,
    /// The map applied to the surface's uv first.
    pub to_uv: UvTransform,
}

impl<T: Texel> Checkerboard<T> {
    /// The value at the surface's texture coordinates `uv`.
    #[inline]
    pub fn eval(&self, uv: Vec2) -> T {
        let p = self.to_uv.apply(uv);
        let upper = |x: f32| x - x.floor() > 0.5;
        let same = upper(p.x) == upper(p.y);
        if same == T::CHECKER_SAME_IS_COLOR0 {
            self.color0
        } else {
            self.color1
        }
    }
}

impl<T: fmt::Debug> fmt::Display for Checkerboard<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "checkerboard {:?} / {:?}", self.color0, self.color1)?;
        if !self.to_uv.is_identity() {
            write!(f, ", {}", self.to_uv)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Rgb;

    #[test]
    fn quadrants_alternate_and_scalar_lookups_swap_as_mitsuba() {
        let colours = Checkerboard {
            color0: Rgb::splat(0.4),
            color1: Rgb::splat(0.2),
            to_uv: UvTransform::IDENTITY,
        };
        assert_eq!(colours.eval(Vec2::new(0.25, 0.25)), Rgb::splat(0.4));
        assert_eq!(colours.eval(Vec2::new(0.75, 0.75)), Rgb::splat(0.4));
        assert_eq!(colours.eval(Vec2::new(0.75, 0.25)), Rgb::splat(0.2));
        assert_eq!(colours.eval(Vec2::new(-0.25, 0.25)), Rgb::splat(0.2));
        let numbers = Checkerboard {
            color0: 0.4f32,
            color1: 0.2,
            to_uv: UvTransform {
                rows: [[4.0, 0.0, 0.0], [0.0, 4.0, 0.0]],
            },
        };
        // Scaled by 4: uv (0.0625, 0.0625) is the first quadrant.
        assert_eq!(numbers.eval(Vec2::new(0.0625, 0.0625)), 0.2);
        assert_eq!(numbers.eval(Vec2::new(0.1875, 0.0625)), 0.4);
    }
}
