//! Axis-aligned bounding boxes.

use glam::Vec3;

/// Relative widening, 2⁻²⁰ (16 ulps), of the computed boxes of analytic
/// shapes, for the rounding of `center ± extent`.
const BOUNDS_ROUNDING: f32 = 1.0 / 1_048_576.0;

/// An axis-aligned box `[min, max]`; empty when some `min > max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds3 {
    /// Lowest corner.
    pub min: Vec3,
    /// Highest corner.
    pub max: Vec3,
}

impl Bounds3 {
    /// The empty box, identity of [`Bounds3::union`].
    pub const EMPTY: Self = Self {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };

    /// The box `center ± half_extent` of an analytic shape, widened by a few
    /// ulps ([`BOUNDS_ROUNDING`]) for the rounding of `center ± half_extent`.
    #[inline]
    pub fn around(center: Vec3, half_extent: Vec3) -> Self {
        let pad = (center.abs() + half_extent) * BOUNDS_ROUNDING;
        Self {
            min: center - half_extent - pad,
            max: center + half_extent + pad,
        }
    }

    /// The smallest box holding both `self` and `other`.
    #[inline]
    pub fn union(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Whether the box holds no point.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// The centre of the box.
    #[inline]
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// The vector from `min` to `max`.
    #[inline]
    pub fn diagonal(&self) -> Vec3 {
        self.max - self.min
    }
}
