//! The adaptive quadrature of the χ² harness: `∫ pdf` over every cell of a
//! grid, with the pdf evaluated in batches — one call for the first rule of
//! every cell, then one call per level of refinement.
//!
//! Each cell is split into [`MIN_SPLIT`]² sub-cells, each integrated by the
//! tensor 3-point Gauss–Legendre rule and refined by quarters where the rule on
//! the quarters disagrees with it (see [`cell_integrals`]). The refinement
//! tree is the one a depth-first recursion would build — each decision
//! depends on its own sub-cell alone — and its sums are taken in the same
//! order, so the integrals do not depend on the batching: a pdf called one
//! point at a time and the same pdf called on arrays give the same bits.

use glam::{Vec2, Vec3};

use crate::frame::Frame;

/// Every cell is first integrated as `MIN_SPLIT × MIN_SPLIT` sub-cells, so
/// that a polygon's corner or sliver between the nodes of a coarser rule is
/// still seen.
const MIN_SPLIT: usize = 4;

/// How many times a sub-cell may be split in four by the adaptive quadrature
/// (down to 1/1024 of a cell across).
const MAX_QUADRATURE_DEPTH: u32 = 8;

/// The relative precision of an integral of an f32 pdf at f32 directions:
/// differences below it are rounding, not a sign to refine.
const PDF_PRECISION: f64 = 1e-5;

/// The quadrature's error budget for a cell, as a fraction of the Poisson
/// noise `√E` of its count: errors this small do not move the statistic.
const QUADRATURE_TOLERANCE_NOISE: f64 = 0.05;

/// Nodes of the 3-point Gauss–Legendre rule on [−1, 1]: 0, ±√(3/5).
const NODES: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
/// Its weights, 5/9, 8/9, 5/9 (Abramowitz & Stegun 25.4.30).
const WEIGHTS: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];

/// A rectangle `[x₀, x₁] × [y₀, y₁]` of a grid's two coordinates.
pub(super) type Rect = ([f64; 2], [f64; 2]);

/// How a grid's two coordinates map to the points where the pdf is
/// evaluated, with the density of the measure there; the per-coordinate work
/// (the trigonometry of `φ` and of `θ`) is done once per row and column of
/// nodes rather than once per node.
pub(super) trait Chart {
    /// Where the pdf is evaluated.
    type Point: Copy;
    /// What the point needs of the first coordinate.
    type X: Copy;
    /// What the point needs of the second coordinate.
    type Y: Copy;
    /// Prepares the first coordinate.
    fn x(&self, x: f64) -> Self::X;
    /// Prepares the second coordinate.
    fn y(&self, y: f64) -> Self::Y;
    /// The point at the prepared coordinates, and the measure's density there.
    fn point(&self, x: Self::X, y: Self::Y) -> (Self::Point, f64);
}

/// Directions at `(φ, θ)` around the `z` axis of `frame`: on the cell
/// `[φ₀, φ₁] × [θ₀, θ₁]`, `dω = sin θ dθ dφ`. Integrating in `θ` rather than
/// `cos θ` keeps pdfs like the `1/(π² sin θ)` of the regular `(θ, φ)` map
/// smooth at the pole.
pub(super) struct SphereChart {
    /// The frame whose `z` axis is the pole.
    pub frame: Frame,
}

impl Chart for SphereChart {
    type Point = Vec3;
    type X = (f64, f64);
    type Y = (f64, f64);
    fn x(&self, phi: f64) -> (f64, f64) {
        phi.sin_cos()
    }
    fn y(&self, theta: f64) -> (f64, f64) {
        theta.sin_cos()
    }
    fn point(&self, (sin_p, cos_p): (f64, f64), (sin_t, cos_t): (f64, f64)) -> (Vec3, f64) {
        let f = self.frame;
        let w = f.s.as_dvec3() * (sin_t * cos_p)
            + f.t.as_dvec3() * (sin_t * sin_p)
            + f.n.as_dvec3() * cos_t;
        (w.as_vec3(), sin_t)
    }
}

/// Points `(x, y)` of the plane, `dA = dx dy`.
pub(super) struct PlaneChart;

impl Chart for PlaneChart {
    type Point = Vec2;
    type X = f32;
    type Y = f32;
    fn x(&self, x: f64) -> f32 {
        x as f32
    }
    fn y(&self, y: f64) -> f32 {
        y as f32
    }
    fn point(&self, x: f32, y: f32) -> (Vec2, f64) {
        (Vec2::new(x, y), 1.0)
    }
}

/// The `n` equal parts of the interval `t`.
pub(super) fn split(t: [f64; 2], n: usize) -> impl Iterator<Item = [f64; 2]> {
    let at = move |k: usize| t[0] + (t[1] - t[0]) * k as f64 / n as f64;
    (0..n).map(move |k| [at(k), at(k + 1)])
}

/// The `n × n` sub-rectangles of `rect`, `x` outer, `y` inner.
fn sub_rects((x, y): Rect, n: usize) -> impl Iterator<Item = Rect> {
    split(x, n).flat_map(move |px| split(y, n).map(move |py| (px, py)))
}

/// The 3 × 3 Gauss–Legendre estimate of `∫∫ pdf` over each of `rects`, the
/// pdf evaluated on all their nodes in one call. The rule is exact for
/// polynomials of degree 5 in each variable; its nodes are inside the cell,
/// so a jump of the pdf on a cell's edge (a hemisphere's horizon on a row
/// boundary) costs nothing, and a pole, where a pdf may be singular, is never
/// evaluated.
///
/// # Panics
/// If the pdf returns other than one density per point.
fn gauss_3x3<C: Chart, E>(
    chart: &C,
    pdf: &mut impl FnMut(&[C::Point]) -> Result<Vec<f64>, E>,
    rects: &[Rect],
) -> Result<Vec<f64>, E> {
    let mut points = Vec::with_capacity(9 * rects.len());
    let mut measure = Vec::with_capacity(9 * rects.len());
    for &(x, y) in rects {
        let (cx, hx) = (0.5 * (x[0] + x[1]), 0.5 * (x[1] - x[0]));
        let (cy, hy) = (0.5 * (y[0] + y[1]), 0.5 * (y[1] - y[0]));
        let xs = NODES.map(|t| chart.x(cx + hx * t));
        let ys = NODES.map(|t| chart.y(cy + hy * t));
        for &xi in &xs {
            for &yj in &ys {
                let (point, density) = chart.point(xi, yj);
                points.push(point);
                measure.push(density);
            }
        }
    }
    let values = pdf(&points)?;
    assert_eq!(
        values.len(),
        points.len(),
        "the pdf must return one density per point"
    );
    let estimates = rects
        .iter()
        .zip(values.chunks_exact(9).zip(measure.chunks_exact(9)))
        .map(|(&(x, y), (values, measure))| {
            let (hx, hy) = (0.5 * (x[1] - x[0]), 0.5 * (y[1] - y[0]));
            let mut sum = 0.0;
            let mut node = 0;
            for wx in WEIGHTS {
                for wy in WEIGHTS {
                    sum += wx * wy * (values[node] * measure[node]);
                    node += 1;
                }
            }
            sum * hx * hy
        })
        .collect();
    Ok(estimates)
}

/// A node of the refinement tree: a sub-cell's integral, or where its four
/// quarters are.
#[derive(Clone, Copy)]
enum Node {
    /// The integral (not yet known while the sub-cell waits to be refined).
    Leaf(f64),
    /// The index of the first of its four quarters.
    Split(usize),
}

/// A sub-cell waiting for its quarters' estimates.
struct Pending {
    /// Its node in the tree.
    node: usize,
    rect: Rect,
    /// Its own estimate.
    whole: f64,
    tolerance: f64,
    depth: u32,
}

/// `∫∫ pdf` over each of `cells`, of a histogram of `samples` samples: the
/// 3 × 3 rule on `MIN_SPLIT²` sub-cells, each refined with its share of the
/// budget `QUADRATURE_TOLERANCE_NOISE · √E / N` (`E` the cell's expected
/// count; a jump of the pdf crosses about `MIN_SPLIT` of the sub-cells, which
/// share it). A sub-cell keeps the rule on its four quarters where that
/// agrees with its own estimate within its tolerance (or within the pdf's own
/// precision); elsewhere each quarter is refined in turn with half the
/// tolerance (a line of jumps crosses twice as many sub-cells at each level),
/// down to [`MAX_QUADRATURE_DEPTH`]. Cells that a jump of the pdf crosses (a
/// polygon's edge, a cone's rim) refine along it, a point singularity refines
/// around itself, smooth cells stop at once; a feature between the nodes of
/// both rules is missed (see the harness's notes on singular pdfs).
///
/// # Panics
/// If the pdf returns other than one density per point.
pub(super) fn cell_integrals<C: Chart, E>(
    chart: &C,
    cells: &[Rect],
    samples: f64,
    pdf: &mut impl FnMut(&[C::Point]) -> Result<Vec<f64>, E>,
) -> Result<Vec<f64>, E> {
    let per_cell = MIN_SPLIT * MIN_SPLIT;
    let parts: Vec<Rect> = cells
        .iter()
        .flat_map(|&cell| sub_rects(cell, MIN_SPLIT))
        .collect();
    let estimates = gauss_3x3(chart, pdf, &parts)?;
    let mut nodes = Vec::with_capacity(parts.len());
    let mut frontier = Vec::with_capacity(parts.len());
    for (parts, estimates) in parts.chunks(per_cell).zip(estimates.chunks(per_cell)) {
        let estimate: f64 = estimates.iter().sum();
        let budget =
            QUADRATURE_TOLERANCE_NOISE * (estimate.abs() * samples).max(1.0).sqrt() / samples;
        let tolerance = budget / MIN_SPLIT as f64;
        for (&rect, &whole) in parts.iter().zip(estimates) {
            frontier.push(Pending {
                node: nodes.len(),
                rect,
                whole,
                tolerance,
                depth: 0,
            });
            nodes.push(Node::Leaf(f64::NAN));
        }
    }
    // One level of the tree per batch of the pdf.
    while !frontier.is_empty() {
        let quarters: Vec<Rect> = frontier.iter().flat_map(|p| sub_rects(p.rect, 2)).collect();
        let estimates = gauss_3x3(chart, pdf, &quarters)?;
        let mut next = Vec::new();
        for (pending, (quarters, estimates)) in frontier
            .iter()
            .zip(quarters.chunks_exact(4).zip(estimates.chunks_exact(4)))
        {
            let sum: f64 = estimates.iter().sum();
            let settled =
                (sum - pending.whole).abs() <= pending.tolerance.max(PDF_PRECISION * sum.abs());
            if pending.depth == MAX_QUADRATURE_DEPTH || settled {
                nodes[pending.node] = Node::Leaf(sum);
                continue;
            }
            nodes[pending.node] = Node::Split(nodes.len());
            for (&rect, &whole) in quarters.iter().zip(estimates) {
                next.push(Pending {
                    node: nodes.len(),
                    rect,
                    whole,
                    tolerance: 0.5 * pending.tolerance,
                    depth: pending.depth + 1,
                });
                nodes.push(Node::Leaf(f64::NAN));
            }
        }
        frontier = next;
    }
    Ok((0..cells.len())
        .map(|cell| {
            (cell * per_cell..(cell + 1) * per_cell)
                .map(|part| integral(&nodes, part))
                .sum()
        })
        .collect())
}

/// The integral under `node`: its own, or the sum of its quarters'.
fn integral(nodes: &[Node], node: usize) -> f64 {
    match nodes[node] {
        Node::Leaf(value) => value,
        Node::Split(first) => (first..first + 4).map(|q| integral(nodes, q)).sum(),
    }
}
