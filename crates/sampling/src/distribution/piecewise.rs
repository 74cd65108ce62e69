//! Piecewise-constant densities on `[0, 1)` and `[0, 1)²` (environment maps),
//! sampled by inversion.

use glam::Vec2;

use super::{DiscreteDistribution, DistributionError, validated_total};

/// The most bins a piecewise-constant density may have along one axis: with
/// at most 2²⁴ bins every bin `[i/n, (i+1)/n)` contains an f32, so a sample
/// can always be placed in the bin it was drawn from.
pub const MAX_BINS: usize = 1 << 24;

/// The density on `[0, 1)` that is proportional to `values[i]` on the bin
/// `[i/n, (i+1)/n)`: `f(x) = n · p_i` with `p_i = values[i] / Σ_j values[j]`.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseConstant1D {
    bins: DiscreteDistribution,
}

/// One draw from a [`PiecewiseConstant1D`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiecewiseSample1D {
    /// The point, in `[0, 1)`.
    pub x: f32,
    /// The density at `x` with respect to length on `[0, 1)`.
    pub pdf: f32,
    /// The bin that holds `x`.
    pub index: usize,
}

impl PiecewiseConstant1D {
    /// The density proportional to the step function `values`.
    ///
    /// Errors: those of [`DiscreteDistribution::new`], and more than
    /// [`MAX_BINS`] values.
    pub fn new(values: &[f32]) -> Result<Self, DistributionError> {
        Self::from_values(values)
    }

    fn from_values<W: Copy + Into<f64>>(values: &[W]) -> Result<Self, DistributionError> {
        if values.len() > MAX_BINS {
            return Err(DistributionError::TooManyBins {
                len: values.len(),
                max: MAX_BINS,
            });
        }
        Ok(Self {
            bins: DiscreteDistribution::from_weights(values)?,
        })
    }

    /// The number of bins.
    pub fn len(&self) -> usize {
        self.bins.len()
    }

    /// Always `false`: a density has at least one bin.
    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }

    /// Draws `x` from the uniform `u ∈ [0, 1)`: bin `i` by CDF inversion,
    /// then `x = (i + r) / n` with the remainder `r`, uniform in the bin.
    pub fn sample(&self, u: f32) -> PiecewiseSample1D {
        let bin = self.bins.sample(u);
        PiecewiseSample1D {
            x: point_in_bin(bin.index, bin.remainder, self.len()),
            pdf: self.density(bin.index),
            index: bin.index,
        }
    }

    /// The density at `x`: `n · p_i` on bin `i`, zero outside `[0, 1)`.
    pub fn pdf(&self, x: f32) -> f32 {
        bin_of(x, self.len()).map_or(0.0, |i| self.density(i))
    }

    /// `n · p_i`, the density on bin `i`.
    fn density(&self, i: usize) -> f32 {
        self.bins.probability(i).value() * self.len() as f32
    }
}

/// The bin `⌊x n⌋` of `x ∈ [0, 1)`, or `None` outside. With `n ≤ 2²⁴` the
/// product of a 24-bit f32 and `n` is exact in f64, so bins are exact.
fn bin_of(x: f32, n: usize) -> Option<usize> {
    (0.0..1.0)
        .contains(&x)
        .then(|| (f64::from(x) * n as f64) as usize)
}

/// The f32 nearest `(i + r) / n`, moved by whole ulps into `[i/n, (i+1)/n)`
/// where rounding pushed it across an edge: sample and pdf then agree on the
/// bin. The loops end after a step or two because the bin holds an f32.
fn point_in_bin(i: usize, r: f32, n: usize) -> f32 {
    let (low, high, n) = (i as f64, (i + 1) as f64, n as f64);
    let mut x = ((low + f64::from(r)) / n) as f32;
    while f64::from(x) * n >= high {
        x = x.next_down();
    }
    while f64::from(x) * n < low {
        x = x.next_up();
    }
    x
}

/// The density on `[0, 1)²` proportional to a `width × height` grid of
/// values, row `y` covering `[y/height, (y+1)/height)`: `f(x, y) =
/// width · height · v_{x,y} / Σ v`. Sampled as the row from the marginal
/// density of the rows, then the column from that row's conditional density.
///
/// Densities are with respect to area on the unit square: a plain f32, not a
/// [`Pdf<Area>`](crate::pdf::Pdf), because it is a density in parameter
/// space. An environment map converts it to solid angle with the Jacobian of
/// its parameterisation (for the equirectangular map `pdf_ω = pdf / (2π² sin
/// θ)`) before it meets any other pdf.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseConstant2D {
    width: usize,
    height: usize,
    /// The density of the row coordinate, proportional to the row sums.
    marginal: PiecewiseConstant1D,
    /// The density of the column coordinate in each row. A row of zeros has
    /// marginal probability 0 and gets a uniform conditional it never uses.
    conditionals: Vec<PiecewiseConstant1D>,
}

/// One draw from a [`PiecewiseConstant2D`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiecewiseSample2D {
    /// The point, in `[0, 1)²`.
    pub point: Vec2,
    /// The density at `point` with respect to area on the unit square.
    pub pdf: f32,
}

impl PiecewiseConstant2D {
    /// The density proportional to `values`, row-major (`values[y · width +
    /// x]`). Rows of zeros are allowed as long as some value is positive.
    ///
    /// Errors: `values.len() ≠ width × height`, no values, a negative, NaN or
    /// infinite value (named by its row-major index), all values zero, or a
    /// side longer than [`MAX_BINS`].
    pub fn new(values: &[f32], width: usize, height: usize) -> Result<Self, DistributionError> {
        if width.checked_mul(height) != Some(values.len()) {
            return Err(DistributionError::ShapeMismatch {
                len: values.len(),
                width,
                height,
            });
        }
        if validated_total(values)? == 0.0 {
            return Err(DistributionError::AllZero);
        }
        // Here width > 0, since the values are not empty.
        let row_sums: Vec<f64> = values
            .chunks_exact(width)
            .map(|row| row.iter().copied().map(f64::from).sum())
            .collect();
        let uniform_row = vec![1.0f32; width];
        let conditionals = values
            .chunks_exact(width)
            .zip(&row_sums)
            .map(|(row, &sum)| PiecewiseConstant1D::new(if sum > 0.0 { row } else { &uniform_row }))
            .collect::<Result<_, _>>()?;
        let marginal = PiecewiseConstant1D::from_values(&row_sums)?;
        Ok(Self {
            width,
            height,
            marginal,
            conditionals,
        })
    }

    /// The number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Draws a point from `u ∈ [0, 1)²`: `u.y` picks the row coordinate from
    /// the marginal, `u.x` the column coordinate from the row's conditional;
    /// `pdf = p(y) · p(x | y)`.
    pub fn sample(&self, u: Vec2) -> PiecewiseSample2D {
        let y = self.marginal.sample(u.y);
        let x = self.conditionals[y.index].sample(u.x);
        PiecewiseSample2D {
            point: Vec2::new(x.x, y.x),
            pdf: y.pdf * x.pdf,
        }
    }

    /// The density at `point`, `p(y) · p(x | y)`; zero outside `[0, 1)²`.
    /// Bit-identical to the `pdf` that [`PiecewiseConstant2D::sample`]
    /// returns with the point.
    pub fn pdf(&self, point: Vec2) -> f32 {
        bin_of(point.y, self.height).map_or(0.0, |row| {
            self.marginal.density(row) * self.conditionals[row].pdf(point.x)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_dimensional_samples_land_in_their_bin_with_its_density() {
        let d = PiecewiseConstant1D::new(&[1.0, 0.0, 3.0]).expect("valid values");
        // p = (1/4, 0, 3/4), f = 3 p.
        assert_eq!((d.pdf(0.1), d.pdf(0.5), d.pdf(0.9)), (0.75, 0.0, 2.25));
        assert_eq!((d.pdf(-0.1), d.pdf(1.0), d.pdf(f32::NAN)), (0.0, 0.0, 0.0));
        // u = 0.125 is half-way through the first bin's probability.
        let s = d.sample(0.125);
        assert_eq!((s.index, s.pdf), (0, 0.75));
        assert!((s.x - 1.0 / 6.0).abs() < 1e-7);
        assert_eq!(d.sample(0.25).x, 2.0 / 3.0);
        assert!(d.sample(1.0).x < 1.0);
        assert_eq!((d.len(), d.is_empty()), (3, false));
    }

    #[test]
    fn the_most_bins_allowed_still_hold_their_samples() {
        // At 2²⁴ bins those in [1/2, 1) are one f32 wide: the limit is the
        // last count at which every bin can hold its sample.
        let d = PiecewiseConstant1D::new(&vec![1.0f32; MAX_BINS]).expect("MAX_BINS bins");
        assert_eq!(d.len(), MAX_BINS);
        for u in [0.0, 0.3, 0.5, 0.75, 1.0f32.next_down()] {
            let s = d.sample(u);
            assert_eq!(bin_of(s.x, MAX_BINS), Some(s.index), "u = {u}");
            assert_eq!(s.pdf, 1.0, "u = {u}");
        }
    }

    #[test]
    fn rounding_never_pushes_a_point_out_of_its_bin() {
        // Bins of odd count have edges that are not f32s; with a remainder
        // just below 1, (i + r)/n rounds onto or across the next edge.
        for n in [3usize, 7, 10, 1000, 99_999] {
            for i in [0, n / 3, n - 1] {
                for r in [0.0, 0.5, 1.0f32.next_down()] {
                    let x = point_in_bin(i, r, n);
                    assert_eq!(bin_of(x, n), Some(i), "n = {n}, i = {i}, r = {r}");
                }
            }
        }
    }

    #[test]
    fn grids_are_validated() {
        let err = |v: &[f32], w, h| PiecewiseConstant2D::new(v, w, h).err();
        assert_eq!(
            err(&[1.0; 5], 2, 3),
            Some(DistributionError::ShapeMismatch {
                len: 5,
                width: 2,
                height: 3
            })
        );
        assert_eq!(err(&[], 0, 4), Some(DistributionError::Empty));
        assert_eq!(err(&[0.0; 4], 2, 2), Some(DistributionError::AllZero));
        assert_eq!(
            err(&[1.0, 1.0, 1.0, -2.0], 2, 2),
            Some(DistributionError::InvalidWeight {
                index: 3,
                value: -2.0
            })
        );
        assert_eq!(
            err(&[1.0; 2], usize::MAX, 2),
            Some(DistributionError::ShapeMismatch {
                len: 2,
                width: usize::MAX,
                height: 2
            })
        );
        assert_eq!(
            PiecewiseConstant1D::from_values(&vec![1.0f32; MAX_BINS + 1]).err(),
            Some(DistributionError::TooManyBins {
                len: MAX_BINS + 1,
                max: MAX_BINS
            })
        );
    }

    #[test]
    fn two_dimensional_density_and_zero_rows() {
        // Row 0 is all zeros; the mean value is 1, so pdf = value.
        let d = PiecewiseConstant2D::new(&[0.0, 0.0, 1.0, 3.0], 2, 2).expect("valid grid");
        assert_eq!((d.width(), d.height()), (2, 2));
        assert_eq!(d.pdf(Vec2::new(0.25, 0.25)), 0.0);
        assert_eq!(d.pdf(Vec2::new(0.25, 0.75)), 1.0);
        assert_eq!(d.pdf(Vec2::new(0.75, 0.75)), 3.0);
        assert_eq!(d.pdf(Vec2::new(0.75, 1.0)), 0.0);
        for u in [
            Vec2::ZERO,
            Vec2::splat(0.5),
            Vec2::splat(1.0f32.next_down()),
        ] {
            let s = d.sample(u);
            assert!(s.point.y >= 0.5 && s.point.y < 1.0, "never the zero row");
            assert_eq!(s.pdf, d.pdf(s.point));
        }
    }
}
