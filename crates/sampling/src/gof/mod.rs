//! Pearson χ² goodness-of-fit tests that prove a warp samples the density it claims.
//!
//! A warp and its pdf are two independent pieces of code that must agree; a
//! wrong pdf still makes an image, only a biased one. The test draws
//! [`ChiSquareConfig::samples`] points through the warp, counts them in the
//! cells of a grid over the warp's domain, and compares the counts with the
//! expected counts `N ∫_cell pdf`, obtained by deterministic adaptive quadrature
//! inside each cell (see below). The model is pbrt-v4's `Chi2Test` (`sampling_test.cpp`) and
//! Mitsuba 3's `chi2.py`:
//!
//! - cells whose expected count is below [`MIN_EXPECTED_COUNT`] are pooled into
//!   one cell (Cochran's rule: the χ² law of the statistic needs every expected
//!   count ≥ 5); cells are pooled smallest first until the pool itself reaches
//!   the bound. Cells of expected count zero join the pool too, so that samples
//!   where the pdf claims there can be none weigh against the warp;
//! - the statistic is `X² = Σ (O − E)² / E` over the cells left, with
//!   `cells − 1` degrees of freedom (no parameter is fitted), and the p-value is
//!   the χ² survival function `P(χ²_dof ≥ X²)`;
//! - a sample that is NaN, not a unit vector, or outside the domain makes the
//!   test fail whatever the statistic, and so does a pdf whose integral over the
//!   domain misses 1 by more than [`INTEGRAL_TOLERANCE`] (a normalisation check
//!   the quadrature gives for free, and which the statistic alone is too weak to
//!   see: a pdf 1 % too large moves `X²` by about `N · 10⁻⁴`).
//!
//! # The quadrature
//!
//! Each cell is split into 4 × 4 sub-cells, each integrated by the tensor
//! 3-point Gauss–Legendre rule and refined by quarters where the rule on the
//! quarters disagrees with it, until the error estimate of the cell is within
//! 5 % of the Poisson noise `√E` of its count (so it cannot move the
//! statistic). The sphere is integrated in `(φ, θ)`, `dω = sin θ dθ dφ`,
//! which keeps the `1/(π² sin θ)` of the regular `(θ, φ)` map smooth at the
//! pole. The nodes lie inside the cells: a jump of the pdf on a cell's edge
//! (a hemisphere's horizon on a row boundary) costs nothing, and a pole is
//! never evaluated. The pdf is evaluated in batches, one per level of
//! refinement (`quadrature`), so a vectorised pdf — an array function, one
//! written in Python — is tested by [`chi_square_sphere_batch`] and
//! [`chi_square_rect_batch`] exactly as a scalar one is.
//!
//! What no quadrature that does not know a pdf's features can promise: a
//! feature that falls between all the nodes of a cell is missed. A polygon's
//! corner poking less than ~1/24 of a cell into it is the usual case, and
//! costs a few units of `X²`, well within its spread `√(2 dof)`. Worse is an
//! integrable singularity away from the pole whose mass is concentrated in a
//! thin wedge: the half-vector Jacobian `1 / (4 |ωo·h|)` at `ωi = −ωo` for a
//! grazing `ωo`. Put such a point at the pole of the grid ([`SphereGrid::cap`]
//! with `cos_min = −1` covers the whole sphere), where `sin θ` cancels it; a
//! normalisation error in [`ChiSquareOutcome::integral`] is the symptom.
//!
//! The numbers of sample `i` are `SampleStream::new(seed, 0, i).next_2d()`, so
//! every outcome is a pure function of the warp, the pdf, the grid and the
//! configuration: a test that passes once passes always.
//!
//! Several tests at significance `α` each reject a correct warp with
//! probability `1 − (1 − α)^n`; [`sidak_alpha`] gives the per-test level that
//! keeps the family's level at `α`.
//!
//! ```
//! use sampling::gof::{ChiSquareConfig, RectGrid, chi_square_rect};
//! use sampling::Vec2;
//!
//! // x = √u₁ has density 2x on [0, 1]; y = u₂ is uniform.
//! let outcome = chi_square_rect(
//!     |u| Vec2::new(u.x.sqrt(), u.y),
//!     |p| 2.0 * p.x as f64,
//!     &RectGrid::unit(40, 40),
//!     &ChiSquareConfig { samples: 200_000, seed: 1 },
//! );
//! assert!(outcome.passes(0.01), "{outcome}");
//! ```

use std::convert::Infallible;
use std::f64::consts::{PI, TAU};
use std::fmt;

use glam::{DVec3, Vec2, Vec3};
use statrs::distribution::{ChiSquared, ContinuousCDF};

use crate::frame::Frame;
use crate::rng::SampleStream;

mod quadrature;

use quadrature::{PlaneChart, Rect, SphereChart, cell_integrals, split};

/// Cells expected to hold fewer samples than this are pooled (Cochran 1954).
pub const MIN_EXPECTED_COUNT: f64 = 5.0;

/// The largest `|∫ pdf − 1|` a passing test may show.
pub const INTEGRAL_TOLERANCE: f64 = 1e-3;

/// How far from 1 the length of a sampled direction may be.
const UNIT_LENGTH_TOLERANCE: f64 = 1e-3;

/// How many samples to draw, and from which stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChiSquareConfig {
    /// Number of samples `N`; sample `i` uses stream index `i`.
    pub samples: u32,
    /// Seed of the [`SampleStream`]s.
    pub seed: u64,
}

impl Default for ChiSquareConfig {
    /// A million samples (pbrt-v4's count), seed 0.
    fn default() -> Self {
        Self {
            samples: 1_000_000,
            seed: 0,
        }
    }
}

/// A grid over the sphere of directions, uniform in `φ` and in `cos θ` around
/// the `z` axis of `frame`, so that all cells have the same solid angle.
///
/// With `cos_min > −1` the grid covers only the cap `cos θ ≥ cos_min` and the
/// rest of the sphere is one more cell: this zooms onto a narrow lobe (a cone,
/// a cos^1000 lobe) that a grid of the whole sphere would put in a single row.
///
/// Cell `row · n_phi + column` spans `1 − cos θ ∈ [row, row + 1) · Δ` with
/// `Δ = (1 − cos_min) / n_cos` (row 0 touches the pole) and
/// `φ ∈ [column, column + 1) · 2π / n_phi`, `φ = atan2(y, x)` in `[0, 2π)`;
/// the rest of the sphere, if any, is cell `n_phi · n_cos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereGrid {
    /// The frame whose `z` axis is the grid's pole.
    pub frame: Frame,
    /// The smallest `cos θ` the grid covers, in `[−1, 1)`.
    pub cos_min: f64,
    /// Number of cells in `φ`.
    pub n_phi: usize,
    /// Number of cells in `cos θ`.
    pub n_cos: usize,
}

impl SphereGrid {
    /// `n_phi × n_cos` cells over the whole sphere, pole `+z`.
    pub fn whole(n_phi: usize, n_cos: usize) -> Self {
        Self {
            frame: Frame::from_z(Vec3::Z),
            cos_min: -1.0,
            n_phi,
            n_cos,
        }
    }

    /// `n_phi × n_cos` cells over the cap `cos θ ≥ cos_min` around the unit
    /// vector `axis`, and one cell for the rest of the sphere (none when
    /// `cos_min = −1`: the whole sphere with its pole at `axis`).
    pub fn cap(axis: Vec3, cos_min: f64, n_phi: usize, n_cos: usize) -> Self {
        Self {
            frame: Frame::from_z(axis),
            cos_min,
            n_phi,
            n_cos,
        }
    }

    /// Number of cells, the rest of the sphere included.
    pub fn cells(&self) -> usize {
        self.n_phi * self.n_cos + usize::from(self.has_rest())
    }

    /// Whether the cells leave a rest of the sphere, counted as one cell.
    fn has_rest(&self) -> bool {
        self.cos_min > -1.0
    }

    /// The cell of the unit direction `w`, or `None` if `w` is not one.
    fn cell_of(&self, w: Vec3) -> Option<usize> {
        let w = w.as_dvec3();
        let length = w.length();
        if !length.is_finite() || (length - 1.0).abs() > UNIT_LENGTH_TOLERANCE {
            return None;
        }
        let f = self.frame;
        let local = DVec3::new(
            w.dot(f.s.as_dvec3()),
            w.dot(f.t.as_dvec3()),
            w.dot(f.n.as_dvec3()),
        ) / length;
        // 1 − cos θ = sin²θ / (1 + cos θ) near the pole, where 1 − z would
        // lose the digits that a narrow cone lives in.
        let sin2 = local.x * local.x + local.y * local.y;
        let one_minus_cos = if local.z > 0.0 {
            sin2 / (1.0 + local.z)
        } else {
            1.0 - local.z
        };
        let extent = 1.0 - self.cos_min;
        if one_minus_cos > extent {
            return self.has_rest().then_some(self.n_phi * self.n_cos);
        }
        let row = bin(one_minus_cos / extent, self.n_cos);
        let phi = local.y.atan2(local.x).rem_euclid(TAU);
        Some(row * self.n_phi + bin(phi / TAU, self.n_phi))
    }

    /// `∫ pdf dω` over each cell, in cell order, the pdf called in batches.
    fn cell_integrals<E>(
        &self,
        pdf: &mut impl FnMut(&[Vec3]) -> Result<Vec<f64>, E>,
        samples: f64,
    ) -> Result<Vec<f64>, E> {
        // θ of 1 − cos θ = t: 2 asin(√(t/2)), exact where acos(1 − t) is not.
        let theta_of = |t: f64| 2.0 * (0.5 * t).sqrt().min(1.0).asin();
        // Rows are uniform in 1 − cos θ, columns in φ, as in `cell_of`.
        let mut cells: Vec<Rect> = split([0.0, 1.0 - self.cos_min], self.n_cos)
            .flat_map(|t| split([0.0, TAU], self.n_phi).map(move |phi| (phi, t.map(theta_of))))
            .collect();
        let grid_cells = cells.len();
        if self.has_rest() {
            // The rest, θ ∈ [θ_max, π], is one cell of the statistic: its
            // integral is summed over a grid a quarter as fine in each
            // direction.
            let theta_max = theta_of(1.0 - self.cos_min);
            let (n_phi, n_theta) = (self.n_phi.div_ceil(4), self.n_cos.div_ceil(4));
            cells
                .extend(split([0.0, TAU], n_phi).flat_map(|phi| {
                    split([theta_max, PI], n_theta).map(move |theta| (phi, theta))
                }));
        }
        let chart = SphereChart { frame: self.frame };
        let mut integrals = cell_integrals(&chart, &cells, samples, pdf)?;
        if self.has_rest() {
            let rest = integrals.drain(grid_cells..).sum();
            integrals.push(rest);
        }
        Ok(integrals)
    }
}

/// A grid of `n_x × n_y` equal cells over the rectangle `[x0, x1] × [y0, y1]`
/// of the plane; cell `row · n_x + column` spans
/// `x ∈ x0 + [column, column + 1) (x1 − x0) / n_x` and likewise in `y` by `row`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RectGrid {
    /// Left edge.
    pub x0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y0: f64,
    /// Top edge.
    pub y1: f64,
    /// Number of cells in `x`.
    pub n_x: usize,
    /// Number of cells in `y`.
    pub n_y: usize,
}

impl RectGrid {
    /// `n_x × n_y` cells over the unit square `[0, 1]²`.
    pub fn unit(n_x: usize, n_y: usize) -> Self {
        Self {
            x0: 0.0,
            x1: 1.0,
            y0: 0.0,
            y1: 1.0,
            n_x,
            n_y,
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n_x * self.n_y
    }

    /// The cell of `p`, or `None` outside the (closed) rectangle or for NaN.
    fn cell_of(&self, p: Vec2) -> Option<usize> {
        let x = (p.x as f64 - self.x0) / (self.x1 - self.x0);
        let y = (p.y as f64 - self.y0) / (self.y1 - self.y0);
        let inside = |t: f64| (0.0..=1.0).contains(&t);
        (inside(x) && inside(y)).then(|| bin(y, self.n_y) * self.n_x + bin(x, self.n_x))
    }

    /// `∫ pdf dx dy` over each cell, in cell order, the pdf called in batches.
    fn cell_integrals<E>(
        &self,
        pdf: &mut impl FnMut(&[Vec2]) -> Result<Vec<f64>, E>,
        samples: f64,
    ) -> Result<Vec<f64>, E> {
        let cells: Vec<Rect> = split([self.y0, self.y1], self.n_y)
            .flat_map(|y| split([self.x0, self.x1], self.n_x).map(move |x| (x, y)))
            .collect();
        cell_integrals(&PlaneChart, &cells, samples, pdf)
    }
}

/// The bin of `t ∈ [0, 1]` among `n` equal bins, `t = 1` in the last.
fn bin(t: f64, n: usize) -> usize {
    ((t * n as f64) as usize).min(n - 1)
}

/// One term of the statistic that stands out, for the reader of a failure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellDeviation {
    /// The cell's index in the grid's order, `None` for the pooled cell.
    pub cell: Option<usize>,
    /// Samples counted in it.
    pub observed: f64,
    /// Samples the pdf expects in it.
    pub expected: f64,
}

/// The outcome of a χ² test; [`ChiSquareOutcome::passes`] decides, `Display`
/// explains (use it as the assertion message).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChiSquareOutcome {
    /// Pearson's `X² = Σ (O − E)² / E` after pooling.
    pub statistic: f64,
    /// Cells after pooling, minus one.
    pub degrees_of_freedom: usize,
    /// `P(χ²_dof ≥ X²)`; NaN when there are no degrees of freedom.
    pub p_value: f64,
    /// Cells of the grid or table, before pooling.
    pub cells: usize,
    /// How many of them were pooled into one.
    pub pooled_cells: usize,
    /// Samples drawn (for a table, the sum of the observed counts).
    pub samples: u64,
    /// Samples that were NaN, not unit vectors, or outside the domain.
    pub invalid_samples: u64,
    /// `∫ pdf` over the domain by quadrature (for a table, the sum of the
    /// expected counts over the sum of the observed ones): should be 1.
    pub integral: f64,
    /// The cell with the largest term `(O − E)² / E`.
    pub worst_cell: Option<CellDeviation>,
}

impl ChiSquareOutcome {
    /// Whether the warp is accepted at significance `alpha`: no invalid
    /// sample, a normalised pdf, and `p ≥ alpha`.
    pub fn passes(&self, alpha: f64) -> bool {
        self.invalid_samples == 0
            && (self.integral - 1.0).abs() <= INTEGRAL_TOLERANCE
            && self.p_value >= alpha
    }

    /// The smallest density error this test rejects at significance `alpha`
    /// with probability `power`: the relative error ε of the sampled density
    /// against the claimed one, its root mean square over the (pooled) cells
    /// weighted by their expected probabilities, `ε² = Σ q_i ε_i²`. Such an
    /// error makes `X²` non-central with `λ = N ε²` (Cohen's w² = ε²), and
    /// the test rejects with probability `power` where the non-central law
    /// — in Patnaik's approximation (1949) a scaled central one, `c χ²_ν`
    /// with `c = (k + 2λ)/(k + λ)`, `ν = (k + λ)²/(k + 2λ)`, `k` the degrees
    /// of freedom — has that much mass above the critical value. `NaN`
    /// without degrees of freedom.
    pub fn detectable_error(&self, alpha: f64, power: f64) -> f64 {
        detectable_density_error(self.degrees_of_freedom, self.samples, alpha, power)
    }
}

/// A χ² test's outcome with the histograms it compared, cell by cell in the
/// grid's order (for a [`SphereGrid`] with a rest, the rest last), before
/// pooling.
#[derive(Clone, Debug, PartialEq)]
pub struct ChiSquareHistograms {
    /// The test's outcome.
    pub outcome: ChiSquareOutcome,
    /// Samples counted in each cell.
    pub observed: Vec<f64>,
    /// Samples the pdf expects in each cell, `N ∫_cell pdf`.
    pub expected: Vec<f64>,
}

/// [`ChiSquareOutcome::detectable_error`] of a test with `degrees_of_freedom`
/// and `samples`.
pub fn detectable_density_error(
    degrees_of_freedom: usize,
    samples: u64,
    alpha: f64,
    power: f64,
) -> f64 {
    let Ok(null) = ChiSquared::new(degrees_of_freedom as f64) else {
        return f64::NAN;
    };
    let k = degrees_of_freedom as f64;
    let critical = null.inverse_cdf(1.0 - alpha);
    // The mass above `critical` grows with λ: bisect for where it is `power`.
    let rejects = |lambda: f64| {
        let scale = (k + 2.0 * lambda) / (k + lambda);
        let dof = (k + lambda) * (k + lambda) / (k + 2.0 * lambda);
        ChiSquared::new(dof).is_ok_and(|law| 1.0 - law.cdf(critical / scale) >= power)
    };
    let (mut low, mut high) = (0.0, 1.0);
    while !rejects(high) {
        high *= 2.0;
    }
    for _ in 0..100 {
        let mid = 0.5 * (low + high);
        if rejects(mid) {
            high = mid;
        } else {
            low = mid;
        }
    }
    (high / samples as f64).sqrt()
}

impl fmt::Display for ChiSquareOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "χ² = {:.2} with {} dof, p = {:.3e} ({} cells, {} pooled into one; {} samples, {} invalid; ∫pdf = {:.6}",
            self.statistic,
            self.degrees_of_freedom,
            self.p_value,
            self.cells,
            self.pooled_cells,
            self.samples,
            self.invalid_samples,
            self.integral,
        )?;
        if let Some(w) = self.worst_cell {
            let cell = w
                .cell
                .map_or_else(|| "pooled".to_owned(), |c| c.to_string());
            write!(
                f,
                "; worst cell {cell}: observed {}, expected {:.2}",
                w.observed, w.expected
            )?;
        }
        write!(f, ")")
    }
}

/// χ² test of a warp to the sphere of directions against its solid-angle
/// density `pdf` (which must accept any direction, and return 0 where the
/// warp cannot go), on `grid`.
///
/// # Panics
/// If the grid has no cells or `cos_min` is not in `[−1, 1)`.
pub fn chi_square_sphere(
    mut sample: impl FnMut(Vec2) -> Vec3,
    pdf: impl Fn(Vec3) -> f64,
    grid: &SphereGrid,
    config: &ChiSquareConfig,
) -> ChiSquareOutcome {
    let Ok(histograms) = chi_square_sphere_batch(
        |u| Ok::<_, Infallible>(u.iter().map(|&u| sample(u)).collect()),
        |w| Ok(w.iter().map(|&w| pdf(w)).collect()),
        grid,
        config,
    );
    histograms.outcome
}

/// [`chi_square_sphere`] with a warp and a pdf that take whole arrays (a
/// vectorised function, one written in another language) and may fail:
/// `sample` is called once, with the [`ChiSquareConfig::samples`] points of
/// the unit square in stream order, `pdf` once for the first quadrature rule
/// of every cell and once per level of refinement. The outcome is that of
/// [`chi_square_sphere`] on the same functions, bit for bit; the histograms
/// come with it. The first error of either function ends the test.
///
/// # Panics
/// If the grid has no cells, `cos_min` is not in `[−1, 1)`, or a function
/// returns other than one value per point.
pub fn chi_square_sphere_batch<E>(
    sample: impl FnOnce(&[Vec2]) -> Result<Vec<Vec3>, E>,
    mut pdf: impl FnMut(&[Vec3]) -> Result<Vec<f64>, E>,
    grid: &SphereGrid,
    config: &ChiSquareConfig,
) -> Result<ChiSquareHistograms, E> {
    assert!(
        grid.n_phi > 0 && grid.n_cos > 0,
        "a sphere grid needs cells: {grid:?}"
    );
    assert!(
        (-1.0..1.0).contains(&grid.cos_min),
        "cos_min must lie in [−1, 1): {grid:?}"
    );
    let integrals = grid.cell_integrals(&mut pdf, f64::from(config.samples))?;
    histogram_test(sample, |w| grid.cell_of(w), &integrals, config)
}

/// χ² test of a warp to the plane against its area density `pdf` (0 where the
/// warp cannot go) on `grid`, whose rectangle must hold every sample: the
/// unit square for warps in parameter space (barycentrics, `(u₁, u₂)` of a
/// parallelogram), `[−1, 1]²` for the unit disk.
///
/// # Panics
/// If the grid has no cells or an empty rectangle.
pub fn chi_square_rect(
    mut sample: impl FnMut(Vec2) -> Vec2,
    pdf: impl Fn(Vec2) -> f64,
    grid: &RectGrid,
    config: &ChiSquareConfig,
) -> ChiSquareOutcome {
    let Ok(histograms) = chi_square_rect_batch(
        |u| Ok::<_, Infallible>(u.iter().map(|&u| sample(u)).collect()),
        |p| Ok(p.iter().map(|&p| pdf(p)).collect()),
        grid,
        config,
    );
    histograms.outcome
}

/// [`chi_square_rect`] with a warp and a pdf that take whole arrays and may
/// fail, called as [`chi_square_sphere_batch`]'s are; the outcome is that of
/// [`chi_square_rect`] on the same functions, bit for bit.
///
/// # Panics
/// If the grid has no cells, an empty rectangle, or a function returns other
/// than one value per point.
pub fn chi_square_rect_batch<E>(
    sample: impl FnOnce(&[Vec2]) -> Result<Vec<Vec2>, E>,
    mut pdf: impl FnMut(&[Vec2]) -> Result<Vec<f64>, E>,
    grid: &RectGrid,
    config: &ChiSquareConfig,
) -> Result<ChiSquareHistograms, E> {
    assert!(grid.n_x > 0 && grid.n_y > 0, "a grid needs cells: {grid:?}");
    assert!(
        grid.x0 < grid.x1 && grid.y0 < grid.y1,
        "an empty rectangle: {grid:?}"
    );
    let integrals = grid.cell_integrals(&mut pdf, f64::from(config.samples))?;
    histogram_test(sample, |p| grid.cell_of(p), &integrals, config)
}

/// χ² test of counts `observed[i]` against expected counts `expected[i]` (a
/// discrete distribution's probabilities times the number of draws), pooled
/// as the histograms are.
///
/// # Panics
/// If the two slices differ in length.
pub fn chi_square_table(observed: &[u64], expected: &[f64]) -> ChiSquareOutcome {
    assert_eq!(
        observed.len(),
        expected.len(),
        "one expected count per observed count"
    );
    let observed: Vec<f64> = observed.iter().map(|&o| o as f64).collect();
    let total: f64 = observed.iter().sum();
    pearson(
        &observed,
        expected,
        total as u64,
        0,
        expected.iter().sum::<f64>() / total,
    )
}

/// The per-test significance that keeps `tests` independent tests at family
/// level `alpha` (Šidák 1967): `1 − (1 − α)^(1/tests)`.
pub fn sidak_alpha(alpha: f64, tests: usize) -> f64 {
    // −expm1(ln(1 − α) / n) = 1 − (1 − α)^(1/n), without cancellation.
    -((-alpha).ln_1p() / tests as f64).exp_m1()
}

/// Draw the samples, count them in cells, and compare with `N · integrals`.
fn histogram_test<T, E>(
    sample: impl FnOnce(&[Vec2]) -> Result<Vec<T>, E>,
    cell_of: impl Fn(T) -> Option<usize>,
    integrals: &[f64],
    config: &ChiSquareConfig,
) -> Result<ChiSquareHistograms, E> {
    let u: Vec<Vec2> = (0..config.samples)
        .map(|index| SampleStream::new(config.seed, 0, index).next_2d())
        .collect();
    let points = sample(&u)?;
    assert_eq!(
        points.len(),
        u.len(),
        "the warp must return one point per sample"
    );
    let mut observed = vec![0.0; integrals.len()];
    let mut invalid = 0;
    for point in points {
        match cell_of(point) {
            Some(cell) => observed[cell] += 1.0,
            None => invalid += 1,
        }
    }
    let n = f64::from(config.samples);
    let expected: Vec<f64> = integrals.iter().map(|p| p * n).collect();
    let outcome = pearson(
        &observed,
        &expected,
        u64::from(config.samples),
        invalid,
        integrals.iter().sum(),
    );
    Ok(ChiSquareHistograms {
        outcome,
        observed,
        expected,
    })
}

/// Pearson's statistic with pooling of the cells expected to be small.
fn pearson(
    observed: &[f64],
    expected: &[f64],
    samples: u64,
    invalid_samples: u64,
    integral: f64,
) -> ChiSquareOutcome {
    let mut order: Vec<usize> = (0..expected.len()).collect();
    order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
    // Pool the smallest cells until the pool is large enough (pbrt-v4,
    // Mitsuba 3); a cell of expected count ≥ 5 may still join a pool < 5.
    let (mut pool_observed, mut pool_expected, mut pooled_cells) = (0.0, 0.0, 0);
    let mut terms = 0usize;
    let mut statistic = 0.0;
    let mut worst: Option<(f64, CellDeviation)> = None;
    let mut add_term = |cell, o: f64, e: f64| {
        let term = if o == e { 0.0 } else { (o - e) * (o - e) / e };
        statistic += term;
        terms += 1;
        if worst.is_none_or(|(w, _)| term > w) {
            worst = Some((
                term,
                CellDeviation {
                    cell,
                    observed: o,
                    expected: e,
                },
            ));
        }
    };
    for &i in &order {
        if expected[i] < MIN_EXPECTED_COUNT
            || (pooled_cells > 0 && pool_expected < MIN_EXPECTED_COUNT)
        {
            pool_observed += observed[i];
            pool_expected += expected[i];
            pooled_cells += 1;
        } else {
            add_term(Some(i), observed[i], expected[i]);
        }
    }
    // A pool the pdf gives no mass and the warp no sample is no cell at all.
    if pool_expected > 0.0 || pool_observed > 0.0 {
        add_term(None, pool_observed, pool_expected);
    }
    let degrees_of_freedom = terms.saturating_sub(1);
    let p_value = match ChiSquared::new(degrees_of_freedom as f64) {
        Ok(law) if statistic.is_finite() => law.sf(statistic),
        Ok(_) => 0.0,
        Err(_) => f64::NAN,
    };
    ChiSquareOutcome {
        statistic,
        degrees_of_freedom,
        p_value,
        cells: expected.len(),
        pooled_cells,
        samples,
        invalid_samples,
        integral,
        worst_cell: worst.map(|(_, w)| w),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONFIG: ChiSquareConfig = ChiSquareConfig {
        samples: 200_000,
        seed: 7,
    };

    #[test]
    fn identity_on_the_square_passes_and_a_wrong_pdf_fails() {
        let grid = RectGrid::unit(40, 40);
        let right = chi_square_rect(|u| u, |_| 1.0, &grid, &CONFIG);
        assert!(right.passes(0.01), "{right}");
        assert!((right.integral - 1.0).abs() < 1e-12, "{right}");
        // x = u₁² has density 1/(2√x), not 1.
        let wrong = chi_square_rect(|u| Vec2::new(u.x * u.x, u.y), |_| 1.0, &grid, &CONFIG);
        assert!(wrong.p_value < 1e-12, "{wrong}");
        // Right shape, wrong normalisation: only the integral sees it.
        let scaled = chi_square_rect(|u| u, |_| 1.01, &grid, &CONFIG);
        assert!(!scaled.passes(0.01), "{scaled}");
    }

    #[test]
    fn discontinuous_pdfs_are_integrated_across_their_edges() {
        // The unit disk in [−1, 1]², sampled by rejection-free polar map.
        let grid = RectGrid {
            x0: -1.0,
            x1: 1.0,
            y0: -1.0,
            y1: 1.0,
            n_x: 40,
            n_y: 40,
        };
        let disk = |u: Vec2| {
            let (r, phi) = (u.x.sqrt(), std::f32::consts::TAU * u.y);
            Vec2::new(r * phi.cos(), r * phi.sin())
        };
        let inside = |p: Vec2| {
            if p.length_squared() < 1.0 {
                1.0 / PI
            } else {
                0.0
            }
        };
        let outcome = chi_square_rect(disk, inside, &grid, &CONFIG);
        assert!(outcome.passes(0.01), "{outcome}");
        assert!((outcome.integral - 1.0).abs() < 1e-4, "{outcome}");
    }

    #[test]
    fn uniform_sphere_passes_on_the_whole_sphere_and_on_a_cap() {
        let sphere = |u: Vec2| {
            let z = 1.0 - 2.0 * u.x;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = std::f32::consts::TAU * u.y;
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        };
        let pdf = |_| 1.0 / (4.0 * PI);
        let whole = chi_square_sphere(sphere, pdf, &SphereGrid::whole(100, 50), &CONFIG);
        assert!(whole.passes(0.01), "{whole}");
        assert_eq!(whole.cells, 5000);
        let axis = Vec3::new(1.0, 2.0, -0.5).normalize();
        let cap = chi_square_sphere(sphere, pdf, &SphereGrid::cap(axis, 0.0, 30, 20), &CONFIG);
        assert!(cap.passes(0.01), "{cap}");
        assert_eq!(cap.cells, 601);
        // The same warp against a pdf that favours the upper hemisphere.
        let skewed = |w: Vec3| (1.0 + 0.2 * w.z as f64) / (4.0 * PI);
        let wrong = chi_square_sphere(sphere, skewed, &SphereGrid::whole(100, 50), &CONFIG);
        assert!(wrong.p_value < 1e-6, "{wrong}");
    }

    #[test]
    fn batches_give_the_scalar_outcome_with_the_histograms() {
        let grid = SphereGrid::cap(Vec3::Z, 0.0, 20, 10);
        let sample = crate::warp::sample_uniform_cone;
        let (sample, pdf) = (
            |u| sample(u, 0.3),
            |w| crate::warp::uniform_cone_pdf(w, 0.3).value() as f64,
        );
        let scalar = chi_square_sphere(sample, pdf, &grid, &CONFIG);
        let mut calls = 0;
        let batch = chi_square_sphere_batch(
            |u| Ok::<_, ()>(u.iter().map(|&u| sample(u)).collect()),
            |w| {
                calls += 1;
                Ok(w.iter().map(|&w| pdf(w)).collect())
            },
            &grid,
            &CONFIG,
        )
        .unwrap();
        assert_eq!(batch.outcome, scalar);
        // The first rule, then one call per level of the cone's rim.
        assert!((2..=10).contains(&calls), "{calls} calls");
        assert_eq!(batch.observed.len(), grid.cells());
        assert_eq!(
            batch.observed.iter().sum::<f64>(),
            f64::from(CONFIG.samples)
        );
        let mass = batch.expected.iter().sum::<f64>() / f64::from(CONFIG.samples);
        assert!((mass - 1.0).abs() < 1e-4, "{mass}");
        // The rest of the sphere, below the cap, is the last cell: empty.
        assert_eq!(batch.observed.last(), Some(&0.0));
        assert!(batch.expected.last().unwrap().abs() < 1e-9);

        // The first error ends the test.
        let grid = RectGrid::unit(4, 4);
        let no_pdf = chi_square_rect_batch(|u| Ok(u.to_vec()), |_| Err("no pdf"), &grid, &CONFIG);
        assert_eq!(no_pdf, Err("no pdf"));
        let no_warp = chi_square_rect_batch(
            |_| Err("no warp"),
            |p| Ok(vec![1.0; p.len()]),
            &grid,
            &CONFIG,
        );
        assert_eq!(no_warp, Err("no warp"));
    }

    #[test]
    fn invalid_samples_fail_the_test() {
        let nan = chi_square_rect(
            |u| if u.x < 1e-3 { Vec2::NAN } else { u },
            |_| 1.0,
            &RectGrid::unit(10, 10),
            &CONFIG,
        );
        assert!(nan.invalid_samples > 0 && !nan.passes(0.01), "{nan}");
        let long = chi_square_sphere(
            |_| Vec3::new(0.0, 0.0, 1.01),
            |_| 0.25 / PI,
            &SphereGrid::whole(4, 4),
            &CONFIG,
        );
        assert_eq!(long.invalid_samples, u64::from(CONFIG.samples), "{long}");
    }

    #[test]
    fn small_cells_are_pooled_smallest_first() {
        // 3 + 1 + 0.5 < 5: the next smallest (6) joins the pool, 4 terms left.
        let expected = [100.0, 50.0, 3.0, 1.0, 0.5, 6.0, 40.0];
        let observed = [96, 55, 4, 0, 1, 7, 37];
        let outcome = chi_square_table(&observed, &expected);
        assert_eq!(outcome.pooled_cells, 4, "{outcome}");
        assert_eq!(outcome.degrees_of_freedom, 3, "{outcome}");
        let by_hand = 16.0 / 100.0 + 25.0 / 50.0 + 9.0 / 40.0 + (12.0f64 - 10.5).powi(2) / 10.5;
        assert!((outcome.statistic - by_hand).abs() < 1e-12, "{outcome}");
        // Samples where the pdf puts no mass weigh in through the pool.
        let impossible = chi_square_table(&[30, 2, 3, 100, 100], &[0.0, 2.0, 3.0, 100.0, 100.0]);
        assert!(impossible.p_value < 1e-6, "{impossible}");
    }

    #[test]
    fn sidak_keeps_the_family_level() {
        assert!((sidak_alpha(0.01, 1) - 0.01).abs() < 1e-15);
        for (alpha, n) in [(0.01, 40), (0.05, 10), (1e-6, 1000)] {
            let each = sidak_alpha(alpha, n);
            // Šidák is a hair less strict than Bonferroni's α / n.
            assert!(
                each > alpha / n as f64 && each < alpha / n as f64 * (1.0 + alpha),
                "{each}"
            );
            assert!((1.0 - (1.0 - each).powi(n as i32) - alpha).abs() < 1e-12);
        }
    }
}
