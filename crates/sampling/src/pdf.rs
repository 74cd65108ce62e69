//! Probability densities that carry their measure.
//!
//! A density with respect to solid angle, to area or to counting measure is a
//! [`Pdf<M>`] with `M` one of [`SolidAngle`], [`Area`], [`Discrete`]. Densities
//! of one measure add, scale and compare; densities of different measures do
//! not even compile together, which rules out the classic MIS bug of weighting
//! an area pdf against a solid-angle pdf. The one bridge between area and solid
//! angle is [`area_to_solid_angle`] (and its inverse).
//!
//! ```compile_fail
//! use sampling::pdf::{Pdf, Area, SolidAngle};
//! let a = Pdf::<Area>::new(1.0);
//! let w = Pdf::<SolidAngle>::new(1.0);
//! let _ = a + w; // different measures: rejected at compile time
//! ```

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Add, AddAssign, Mul};

/// Density with respect to solid angle (sr⁻¹).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct SolidAngle;
/// Density with respect to surface area (m⁻²).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Area;
/// Probability of a discrete choice (counting measure).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Discrete;

/// A density value with its measure `M` in the type.
pub struct Pdf<M> {
    value: f32,
    measure: PhantomData<M>,
}

impl<M> Pdf<M> {
    /// The density `value` with respect to measure `M`.
    #[inline]
    pub const fn new(value: f32) -> Self {
        Self {
            value,
            measure: PhantomData,
        }
    }

    /// The zero density (the sample could not have been generated).
    pub const ZERO: Self = Self::new(0.0);

    /// The raw number, for the final division `f / pdf`.
    #[inline]
    pub const fn value(self) -> f32 {
        self.value
    }

    /// Whether the density is positive and finite, i.e. usable as a divisor.
    #[inline]
    pub fn is_positive(self) -> bool {
        // Two compares; `is_finite` here compiles to a dozen integer
        // instructions classifying the float.
        self.value > 0.0 && self.value <= f32::MAX
    }
}

// Manual impls: derives would demand `M: Clone` etc. on the marker.
impl<M> Clone for Pdf<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for Pdf<M> {}
impl<M> PartialEq for Pdf<M> {
    fn eq(&self, other: &Self) -> bool {
        self.value == other.value
    }
}
impl<M> PartialOrd for Pdf<M> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.value.partial_cmp(&other.value)
    }
}
impl<M> Default for Pdf<M> {
    fn default() -> Self {
        Self::ZERO
    }
}
impl<M: Default + fmt::Debug> fmt::Debug for Pdf<M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Pdf<{:?}>({})", M::default(), self.value)
    }
}

impl<M> Add for Pdf<M> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::new(self.value + rhs.value)
    }
}
impl<M> AddAssign for Pdf<M> {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        self.value += rhs.value;
    }
}
/// Scaling by a probability (a mixture weight) keeps the measure.
impl<M> Mul<f32> for Pdf<M> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: f32) -> Self {
        Self::new(self.value * rhs)
    }
}
/// A discrete choice followed by a continuous sample: the joint density keeps
/// the continuous measure.
impl<M> Mul<Pdf<M>> for Pdf<Discrete> {
    type Output = Pdf<M>;
    #[inline]
    fn mul(self, rhs: Pdf<M>) -> Pdf<M> {
        Pdf::new(self.value * rhs.value)
    }
}

/// How likely a sample was: a density in measure `M`, or the marker of a
/// delta distribution (a point light, a mirror) whose one outcome has
/// probability 1 and no density. An estimator divides by a density; a delta
/// sample's value already is the integral over its one outcome, so it
/// divides by nothing (or by the discrete probability of choosing it), and
/// in multiple importance sampling it has weight 1, since no other technique
/// can produce it.
#[derive(Clone, Copy, PartialEq)]
pub enum Density<M> {
    /// A density with respect to `M`.
    Continuous(Pdf<M>),
    /// A delta distribution.
    Delta,
}

impl<M: Default + fmt::Debug> fmt::Debug for Density<M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Continuous(pdf) => pdf.fmt(f),
            Self::Delta => f.write_str("Delta"),
        }
    }
}

impl<M> Density<M> {
    /// The density; `None` for a delta.
    #[inline]
    pub fn continuous(self) -> Option<Pdf<M>> {
        match self {
            Self::Continuous(pdf) => Some(pdf),
            Self::Delta => None,
        }
    }

    /// Whether the sample came from a delta distribution.
    #[inline]
    pub fn is_delta(self) -> bool {
        matches!(self, Self::Delta)
    }
}

/// Area density at a light point `q` → solid-angle density seen from `p`:
/// `pdf_ω = pdf_A ‖p − q‖² / |cos θq|`, from `dω = |cos θq| / ‖p − q‖² dq`.
/// `cos_theta_q` is the cosine between the light's normal at `q` and the
/// direction `q → p`. Returns zero where the light is seen edge-on.
#[inline]
pub fn area_to_solid_angle(
    pdf: Pdf<Area>,
    distance_squared: f32,
    cos_theta_q: f32,
) -> Pdf<SolidAngle> {
    let cos = cos_theta_q.abs();
    if cos == 0.0 {
        return Pdf::ZERO;
    }
    Pdf::new(pdf.value * distance_squared / cos)
}

/// The inverse of [`area_to_solid_angle`]: `pdf_A = pdf_ω |cos θq| / ‖p − q‖²`.
#[inline]
pub fn solid_angle_to_area(
    pdf: Pdf<SolidAngle>,
    distance_squared: f32,
    cos_theta_q: f32,
) -> Pdf<Area> {
    Pdf::new(pdf.value * cos_theta_q.abs() / distance_squared)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_and_solid_angle_conversions_are_inverse() {
        let a = Pdf::<Area>::new(0.25);
        let w = area_to_solid_angle(a, 9.0, 0.5);
        assert_eq!(w.value(), 0.25 * 9.0 / 0.5);
        let back = solid_angle_to_area(w, 9.0, -0.5);
        assert!((back.value() - 0.25).abs() < 1e-7);
        assert_eq!(area_to_solid_angle(a, 1.0, 0.0), Pdf::ZERO);
    }

    #[test]
    fn same_measure_arithmetic() {
        let p = Pdf::<SolidAngle>::new(1.0) * 0.25 + Pdf::new(2.0) * 0.75;
        assert_eq!(p.value(), 1.75);
        let joint = Pdf::<Discrete>::new(0.5) * Pdf::<Area>::new(4.0);
        assert_eq!(joint.value(), 2.0);
        assert!(!Pdf::<Area>::new(f32::INFINITY).is_positive());
    }

    #[test]
    fn only_positive_finite_densities_are_divisors() {
        for (value, positive) in [
            (0.0, false),
            (-0.0, false),
            (-1.0, false),
            (f32::NAN, false),
            (f32::INFINITY, false),
            (f32::from_bits(1), true),
            (1.0, true),
            (f32::MAX, true),
        ] {
            assert_eq!(Pdf::<Area>::new(value).is_positive(), positive, "{value}");
        }
    }

    #[test]
    fn densities_compare_by_value() {
        let (one, two) = (Pdf::<Area>::new(1.0), Pdf::<Area>::new(2.0));
        assert_ne!(one, two);
        assert_eq!(one, Pdf::new(1.0));
        assert_eq!(Pdf::<Area>::default(), Pdf::ZERO);
        assert!(one < two);
        assert_eq!(two.partial_cmp(&one), Some(std::cmp::Ordering::Greater));
        assert_eq!(one.partial_cmp(&one), Some(std::cmp::Ordering::Equal));
        assert_eq!(one.partial_cmp(&Pdf::new(f32::NAN)), None);
        let mut sum = one;
        sum += two;
        assert_eq!(sum.value(), 3.0);
    }

    #[test]
    fn densities_print_their_measure() {
        assert_eq!(format!("{:?}", Pdf::<Area>::new(0.25)), "Pdf<Area>(0.25)");
        let continuous = Density::Continuous(Pdf::<SolidAngle>::new(4.0));
        assert_eq!(format!("{continuous:?}"), "Pdf<SolidAngle>(4)");
        assert_eq!(format!("{:?}", Density::<Discrete>::Delta), "Delta");
    }

    #[test]
    fn a_delta_has_no_density() {
        let pdf = Pdf::<SolidAngle>::new(4.0);
        assert_eq!(Density::Continuous(pdf).continuous(), Some(pdf));
        assert!(!Density::Continuous(pdf).is_delta());
        assert_eq!(Density::<SolidAngle>::Delta.continuous(), None);
        assert!(Density::<SolidAngle>::Delta.is_delta());
    }

    #[test]
    fn clones_keep_the_value() {
        // `vec![x; n]` clones its element n − 1 times.
        let copies = vec![Pdf::<SolidAngle>::new(2.5); 3];
        assert!(copies.iter().all(|p| p.value() == 2.5), "{copies:?}");
    }
}
