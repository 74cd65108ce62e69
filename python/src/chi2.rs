//! `mcrender.gof.chi2`: the χ² harness of `sampling::gof` — the same grids,
//! stream of unit-square points, quadrature, pooling and verdict as the
//! crate's own warp tests — run on a warp and a pdf written in Python, each a
//! vectorised function of a numpy array.

use glam::{Vec2, Vec3};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use sampling::gof::{
    ChiSquareConfig, ChiSquareHistograms, INTEGRAL_TOLERANCE, RectGrid, SphereGrid,
    chi_square_rect_batch, chi_square_sphere_batch,
};

use crate::arrays::rows;
use crate::errors::error;

/// The outcome of a χ² test of a Python warp against its pdf.
#[pyclass(module = "mcrender", name = "Chi2Result", frozen, get_all)]
pub struct Chi2Result {
    /// `P(χ²_dof ≥ X²)`.
    p_value: f64,
    /// Pearson's `X²` after pooling the cells expected to hold fewer than 5.
    statistic: f64,
    /// Degrees of freedom: cells after pooling, minus one.
    dof: usize,
    /// Whether the warp is accepted: no invalid sample, `∫ pdf = 1` within
    /// 10⁻³, and `p ≥ alpha`.
    passed: bool,
    /// `"accepted: …"` or `"rejected: …"` with the reason.
    verdict: String,
    /// The significance the verdict used.
    alpha: f64,
    /// `∫ pdf` over the domain by the harness's quadrature.
    integral: f64,
    /// Samples drawn.
    samples: u64,
    /// Samples that were NaN, not unit vectors, or outside the domain.
    invalid_samples: u64,
    /// Samples counted per cell, `(rows, columns)`: rows in `1 − cos θ` from
    /// the pole and columns in `φ` for directions; rows in `y`, columns in `x`
    /// in the plane.
    observed: Py<PyAny>,
    /// The counts the pdf expects in the same cells, `N ∫_cell pdf`.
    expected: Py<PyAny>,
    /// For `hemisphere`: the samples below the horizon (one more cell of the
    /// statistic); 0 for the other domains.
    observed_rest: f64,
    /// For `hemisphere`: the samples the pdf expects below the horizon.
    expected_rest: f64,
    /// The harness's one-line summary.
    summary: String,
}

#[pymethods]
impl Chi2Result {
    fn __repr__(&self) -> String {
        format!("Chi2Result({}; {})", self.verdict, self.summary)
    }

    fn __bool__(&self) -> bool {
        self.passed
    }
}

/// Which grid a domain is tested on.
enum Grid {
    Sphere(SphereGrid),
    Rect(RectGrid),
}

impl Grid {
    /// The grid of `domain` with `(columns, rows)` cells.
    fn new(domain: &str, (columns, rows): (usize, usize)) -> PyResult<Self> {
        if columns == 0 || rows == 0 || columns.saturating_mul(rows) > 1 << 22 {
            return Err(error(format!(
                "bins must be two counts ≥ 1 with at most 2²² cells, got ({columns}, {rows})"
            )));
        }
        Ok(match domain {
            "sphere" => Self::Sphere(SphereGrid::whole(columns, rows)),
            "hemisphere" => Self::Sphere(SphereGrid::cap(Vec3::Z, 0.0, columns, rows)),
            "disk" => Self::Rect(RectGrid {
                x0: -1.0,
                x1: 1.0,
                y0: -1.0,
                y1: 1.0,
                n_x: columns,
                n_y: rows,
            }),
            "square" => Self::Rect(RectGrid::unit(columns, rows)),
            _ => {
                return Err(error(format!(
                    "unknown domain `{domain}`; the domains are: hemisphere, sphere, disk, square"
                )));
            }
        })
    }
}

/// The default `(columns, rows)` of each domain: about 800 cells, as the
/// crate's warp tests.
fn default_bins(domain: &str) -> (usize, usize) {
    match domain {
        "disk" => (32, 32),
        "square" => (28, 28),
        _ => (40, 20),
    }
}

/// The rows of what a Python function returned, checked to be one per point.
fn returned<const N: usize>(
    value: &Bound<'_, PyAny>,
    function: &str,
    points: usize,
) -> PyResult<Vec<[f32; N]>> {
    let rows = rows::<N>(value, function)?;
    if rows.len() != points {
        return Err(error(format!(
            "{function} returned {} points for {points} inputs",
            rows.len()
        )));
    }
    Ok(rows)
}

/// `sample_fn` applied to the unit-square points `u`, as an `(n, 2)` float64 array.
fn call_warp<const N: usize>(sample_fn: &Bound<'_, PyAny>, u: &[Vec2]) -> PyResult<Vec<[f32; N]>> {
    let py = sample_fn.py();
    let flat: Vec<f64> = u
        .iter()
        .flat_map(|u| [f64::from(u.x), f64::from(u.y)])
        .collect();
    let array = PyArray1::from_vec(py, flat).reshape([u.len(), 2])?;
    returned::<N>(&sample_fn.call1((array,))?, "sample_fn", u.len())
}

/// `pdf_fn` at `points` (an `(m, N)` float64 array), checked to be finite
/// densities ≥ 0, one per point.
fn call_pdf<const N: usize>(pdf_fn: &Bound<'_, PyAny>, points: &[[f32; N]]) -> PyResult<Vec<f64>> {
    let py = pdf_fn.py();
    let flat: Vec<f64> = points.iter().flatten().map(|&c| f64::from(c)).collect();
    let array = PyArray1::from_vec(py, flat).reshape([points.len(), N])?;
    let value = pdf_fn.call1((array,))?;
    let numpy = py.import("numpy")?;
    let densities = numpy.call_method1("asarray", (value, numpy.getattr("float64")?))?;
    let densities: Vec<f64> = densities.call_method0("ravel")?.extract()?;
    if densities.len() != points.len() {
        return Err(error(format!(
            "pdf_fn returned {} densities for {} points",
            densities.len(),
            points.len()
        )));
    }
    if let Some(i) = densities.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err(error(format!(
            "pdf_fn returned {} at {:?}: a density must be finite and ≥ 0",
            densities[i], points[i]
        )));
    }
    Ok(densities)
}

/// Runs the harness of `grid` on the Python functions.
fn run(
    grid: &Grid,
    sample_fn: &Bound<'_, PyAny>,
    pdf_fn: &Bound<'_, PyAny>,
    config: &ChiSquareConfig,
) -> PyResult<ChiSquareHistograms> {
    match grid {
        Grid::Sphere(grid) => chi_square_sphere_batch(
            |u| {
                Ok(call_warp::<3>(sample_fn, u)?
                    .into_iter()
                    .map(Vec3::from)
                    .collect())
            },
            |w| call_pdf(pdf_fn, &w.iter().map(|w| w.to_array()).collect::<Vec<_>>()),
            grid,
            config,
        ),
        Grid::Rect(grid) => chi_square_rect_batch(
            |u| {
                Ok(call_warp::<2>(sample_fn, u)?
                    .into_iter()
                    .map(Vec2::from)
                    .collect())
            },
            |p| call_pdf(pdf_fn, &p.iter().map(|p| p.to_array()).collect::<Vec<_>>()),
            grid,
            config,
        ),
    }
}

/// The χ² goodness-of-fit test of `sample_fn` against `pdf_fn` on `domain`
/// (`hemisphere`, `sphere`, `disk` or `square`) with `n` samples in `bins`
/// `(columns, rows)` cells; see `mcrender.gof.chi2`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (sample_fn, pdf_fn, domain = "hemisphere", n = 1_000_000, bins = None, seed = 0, alpha = 0.01))]
pub fn chi2(
    py: Python<'_>,
    sample_fn: &Bound<'_, PyAny>,
    pdf_fn: &Bound<'_, PyAny>,
    domain: &str,
    n: u32,
    bins: Option<(usize, usize)>,
    seed: u64,
    alpha: f64,
) -> PyResult<Chi2Result> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(error(format!("alpha must lie in (0, 1), got {alpha}")));
    }
    if n == 0 {
        return Err(error("n must be at least 1"));
    }
    let bins = bins.unwrap_or_else(|| default_bins(domain));
    let grid = Grid::new(domain, bins)?;
    let config = ChiSquareConfig { samples: n, seed };
    let histograms = run(&grid, sample_fn, pdf_fn, &config)?;
    let outcome = histograms.outcome;
    let passed = outcome.passes(alpha);
    let verdict = if outcome.invalid_samples > 0 {
        format!(
            "rejected: {} of {} samples are not finite, not unit vectors or outside the {domain}",
            outcome.invalid_samples, outcome.samples
        )
    } else if (outcome.integral - 1.0).abs() > INTEGRAL_TOLERANCE {
        format!(
            "rejected: the pdf integrates to {:.6} over the {domain}, not 1",
            outcome.integral
        )
    } else if passed {
        format!("accepted: p = {:.3e} ≥ α = {alpha}", outcome.p_value)
    } else {
        format!("rejected: p = {:.3e} < α = {alpha}", outcome.p_value)
    };
    let (columns, rows) = bins;
    let (mut observed, mut expected) = (histograms.observed, histograms.expected);
    let cells = columns * rows;
    let (observed_rest, expected_rest) = if observed.len() > cells {
        (observed[cells], expected[cells])
    } else {
        (0.0, 0.0)
    };
    observed.truncate(cells);
    expected.truncate(cells);
    let grid_array = |v: Vec<f64>| -> PyResult<Py<PyAny>> {
        Ok(PyArray1::from_vec(py, v)
            .reshape([rows, columns])?
            .into_any()
            .unbind())
    };
    Ok(Chi2Result {
        p_value: outcome.p_value,
        statistic: outcome.statistic,
        dof: outcome.degrees_of_freedom,
        passed,
        verdict,
        alpha,
        integral: outcome.integral,
        samples: outcome.samples,
        invalid_samples: outcome.invalid_samples,
        observed: grid_array(observed)?,
        expected: grid_array(expected)?,
        observed_rest,
        expected_rest,
        summary: outcome.to_string(),
    })
}
