//! Convergence plots: RMSE and relMSE against samples per pixel, and relMSE
//! against render seconds, on log-log axes; one line per variant (the mean
//! over its runs, with the 95 % band shaded when there are several) and its
//! fitted slopes in the legend; and the slope of an unbiased Monte Carlo
//! estimator as a dashed guide (N^-1/2 for RMSE, N^-1 for relMSE, t^-1
//! against time), with Sobol's expected N^-3/4 (RMSE) dotted when a variant
//! uses Sobol points. Drawn with plotters as PNG (bitmap backend, DejaVu
//! Sans embedded) and SVG.

use std::path::Path;

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::curve::{Curve, Measure};
use super::picture::{Picture, register_font};
use super::tails::FLAT_SLOPE;

/// Distinct colours (Tableau 10), one per variant.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Pixel size of the plot: three panels side by side and the legend.
const SIZE: (u32, u32) = (1500, 500);

/// Width of the legend at the right of the panels.
const LEGEND_WIDTH: u32 = 290;

const GREY: RGBColor = RGBColor(90, 90, 90);

/// Writes the convergence plot of `curves` to `png` and `svg`, titled `title`.
pub fn write_convergence(curves: &[Curve], title: &str, png: &Path, svg: &Path) -> Result<()> {
    register_font();
    let mut picture = Picture::filled(SIZE.0, SIZE.1, [255; 3]);
    {
        let root = BitMapBackend::with_buffer(&mut picture.rgb, SIZE).into_drawing_area();
        draw(&root, curves, title)
            .map_err(|e| anyhow::anyhow!("{}: cannot draw the plot: {e}", png.display()))?;
    }
    picture.write_png(png)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        draw(&root, curves, title)
            .map_err(|e| anyhow::anyhow!("{}: cannot draw the plot: {e}", svg.display()))?;
    }
    std::fs::write(svg, text).with_context(|| format!("{}: cannot write", svg.display()))
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// What a panel's x axis is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Axis {
    Spp,
    Seconds,
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[Curve],
    title: &str,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 20))?;
    let (width, _) = root.dim_in_pixel();
    let (plots, legend_area) = root.split_horizontally(width.saturating_sub(LEGEND_WIDTH));
    let (plots_width, _) = plots.dim_in_pixel();
    let (left, rest) = plots.split_horizontally(plots_width / 3);
    let (middle, right) = rest.split_horizontally(plots_width / 3);
    panel(&left, curves, Measure::Rmse, Axis::Spp)?;
    panel(&middle, curves, Measure::RelMse, Axis::Spp)?;
    panel(&right, curves, Measure::RelMse, Axis::Seconds)?;
    legend(&legend_area, curves)?;
    root.present()
}

/// One entry per variant — its colour, name and both fitted slopes — and the guides.
fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, curves: &[Curve]) -> DrawResult<DB> {
    let name_font = ("sans-serif", 14).into_font().style(FontStyle::Bold);
    let slope_font = ("sans-serif", 12).into_font();
    let show = |s: Option<f64>| s.map_or_else(|| "-".to_owned(), |s| format!("{s:+.2}"));
    let mut y = 50;
    area.draw(&Text::new(
        "fitted log-log slopes (against spp)",
        (10, y - 28),
        ("sans-serif", 13),
    ))?;
    let banded = curves
        .iter()
        .any(|c| c.points.iter().any(|p| p.rmse.half_width.is_some()));
    for (i, c) in curves.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        area.draw(&PathElement::new(
            vec![(10, y + 8), (38, y + 8)],
            colour.stroke_width(3),
        ))?;
        area.draw(&Circle::new((24, y + 8), 3, colour.filled()))?;
        area.draw(&Text::new(c.name.clone(), (46, y), name_font.clone()))?;
        let rmse = c.slope(Measure::Rmse);
        let slopes = if rmse.is_some_and(|s| s > FLAT_SLOPE) {
            format!("RMSE {}: heavy tail, not N^-1/2", show(rmse))
        } else {
            format!(
                "RMSE {}   relMSE {}",
                show(rmse),
                show(c.slope(Measure::RelMse))
            )
        };
        area.draw(&Text::new(slopes, (46, y + 18), slope_font.clone()))?;
        y += 40;
    }
    area.draw(&DashedPathElement::new(
        vec![(10, y + 8), (38, y + 8)],
        8,
        5,
        GREY.stroke_width(1),
    ))?;
    area.draw(&Text::new(
        "unbiased Monte Carlo: N^-1/2 (RMSE),",
        (46, y),
        slope_font.clone(),
    ))?;
    area.draw(&Text::new(
        "N^-1 (relMSE), 1/t against seconds",
        (46, y + 16),
        slope_font.clone(),
    ))?;
    if curves.iter().any(|c| c.sobol) {
        y += 40;
        area.draw(&DashedPathElement::new(
            vec![(10, y + 8), (38, y + 8)],
            2,
            4,
            GREY.stroke_width(2),
        ))?;
        area.draw(&Text::new(
            "Sobol (Owen-scrambled), an edge in 2D:",
            (46, y),
            slope_font.clone(),
        ))?;
        area.draw(&Text::new(
            "N^-3/4 (RMSE), N^-3/2 (relMSE)",
            (46, y + 16),
            slope_font.clone(),
        ))?;
    }
    if banded {
        y += 40;
        area.draw(&Rectangle::new(
            [(10, y + 2), (38, y + 14)],
            GREY.mix(0.25).filled(),
        ))?;
        area.draw(&Text::new(
            "95 % interval over the seeds",
            (46, y),
            slope_font,
        ))?;
    }
    Ok(())
}

/// `(x, mean, low, high)` of a curve's `measure` against `axis`, where the
/// mean is positive and finite (what a log axis can show).
fn series(curve: &Curve, measure: Measure, axis: Axis) -> Vec<(f64, f64, f64, f64)> {
    curve
        .points
        .iter()
        .map(|p| {
            let x = match axis {
                Axis::Spp => f64::from(p.spp),
                Axis::Seconds => p.seconds,
            };
            let value = measure.of(p);
            let (low, high) = value.bounds();
            (x, value.mean, low, high)
        })
        .filter(|&(x, y, _, _)| x > 0.0 && y > 0.0 && y.is_finite())
        .collect()
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[Curve],
    measure: Measure,
    axis: Axis,
) -> DrawResult<DB> {
    let all: Vec<(f64, f64, f64, f64)> = curves
        .iter()
        .flat_map(|c| series(c, measure, axis))
        .collect();
    let (x_lo, x_hi) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let (x_lo, x_hi) = match axis {
        Axis::Spp => (1.0, x_hi.max(2.0)),
        _ if x_hi > 0.0 => (x_lo, x_hi.max(x_lo * 2.0)),
        _ => (1e-3, 1.0),
    };
    let (mut lo, mut hi) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        let low = if p.2 > 0.0 { p.2 } else { p.1 };
        (lo.min(low), hi.max(p.3))
    });
    // The guides from the geometric mean of the curves' first points.
    let k = match axis {
        Axis::Spp => measure.ideal_slope(),
        Axis::Seconds => -1.0,
    };
    let firsts: Vec<(f64, f64)> = curves
        .iter()
        .filter_map(|c| series(c, measure, axis).first().map(|p| (p.0, p.1)))
        .collect();
    let anchor = (!firsts.is_empty()).then(|| {
        let n = firsts.len() as f64;
        let x = (firsts.iter().map(|p| p.0.ln()).sum::<f64>() / n).exp();
        let y = (firsts.iter().map(|p| p.1.ln()).sum::<f64>() / n).exp();
        (x, y)
    });
    let guide = |slope: f64| {
        anchor.map(|(x0, y0)| {
            let at = |x: f64| y0 * (x / x0).powf(slope);
            [(x0, at(x0)), (x_hi, at(x_hi))]
        })
    };
    let unbiased = guide(k);
    let sobol = (axis == Axis::Spp && curves.iter().any(|c| c.sobol))
        .then(|| guide(measure.sobol_slope()))
        .flatten();
    for g in unbiased.iter().chain(&sobol) {
        lo = lo.min(g[1].1);
        hi = hi.max(g[0].1);
    }
    if hi <= 0.0 || !lo.is_finite() {
        (lo, hi) = (1e-3, 1.0);
    }
    let (y0, y1) = (lo / 2.0, hi * 2.0);
    let (caption, x_desc) = match axis {
        Axis::Spp => (
            format!("{} against samples per pixel", measure.label()),
            "samples per pixel",
        ),
        Axis::Seconds => (
            format!("{} against render time", measure.label()),
            "seconds",
        ),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (x_lo..x_hi * 1.3)
                .log_scale()
                .base(if axis == Axis::Spp { 2.0 } else { 10.0 }),
            (y0..y1).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(measure.label())
        // Few enough key points that plotters puts them at the powers of the
        // bases only (more would add 2·10^k … 10·10^k, repeating 10^(k+1)).
        .x_labels(8)
        .y_labels(8)
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.12))
        .x_label_formatter(&|v| match axis {
            Axis::Spp => format!("{v:.0}"),
            Axis::Seconds => format!("{v:.0e}"),
        })
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .draw()?;
    for (i, c) in curves.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let data = series(c, measure, axis);
        if data.iter().any(|p| p.3 > p.1) {
            // The band: up along the upper ends, back along the lower ones
            // (clamped to the axis where a lower end is not positive).
            let band: Vec<(f64, f64)> = data
                .iter()
                .map(|p| (p.0, p.3))
                .chain(data.iter().rev().map(|p| (p.0, p.2.max(y0))))
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(
                band,
                colour.mix(0.18).filled(),
            )))?;
        }
        chart.draw_series(LineSeries::new(
            data.iter().map(|p| (p.0, p.1)),
            colour.stroke_width(2),
        ))?;
        chart.draw_series(
            data.iter()
                .map(|p| Circle::new((p.0, p.1), 3, colour.filled())),
        )?;
    }
    if let Some(g) = unbiased {
        chart.draw_series(DashedLineSeries::new(g, 8, 5, GREY.stroke_width(1)))?;
    }
    if let Some(g) = sobol {
        chart.draw_series(DashedLineSeries::new(g, 2, 4, GREY.stroke_width(2)))?;
    }
    Ok(())
}
