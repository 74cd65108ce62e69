//! Convergence plots: RMSE and relMSE against samples per pixel on log-log
//! axes, one line per strategy with its fitted slope in the legend, and the
//! slope of an unbiased Monte Carlo estimator as a dashed guide (N^-1/2 for
//! RMSE, N^-1 for relMSE, a mean of squares). Drawn with plotters as PNG
//! (bitmap backend, DejaVu Sans embedded) and SVG.

use std::path::Path;

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use sampling::stats::log_log_slope;

use super::picture::{Picture, register_font};
use super::progressive::Snapshot;

/// One strategy's convergence series.
pub struct Series<'a> {
    /// The strategy's name.
    pub name: &'a str,
    /// Its snapshots (spp 1, 2, 4, …).
    pub snapshots: &'a [Snapshot],
}

/// The two measures plotted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Root mean squared error.
    Rmse,
    /// Relative mean squared error.
    RelMse,
}

impl Measure {
    /// The measure of a snapshot.
    pub fn of(self, snapshot: &Snapshot) -> f64 {
        match self {
            Self::Rmse => snapshot.metrics.rmse.overall,
            Self::RelMse => snapshot.metrics.rel_mse.overall,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::Rmse => "RMSE",
            Self::RelMse => "relMSE",
        }
    }

    /// The log-log slope of an unbiased estimator: −1/2 for RMSE, −1 for relMSE.
    pub fn ideal_slope(self) -> f64 {
        match self {
            Self::Rmse => -0.5,
            Self::RelMse => -1.0,
        }
    }
}

/// The fitted log-log slope of `measure` against spp over the points the
/// plot shows; `None` without two of them at distinct spp.
pub fn slope(snapshots: &[Snapshot], measure: Measure) -> Option<f64> {
    let (spp, errors): (Vec<f64>, Vec<f64>) =
        plotted_points(snapshots, measure).into_iter().unzip();
    log_log_slope(&spp, &errors).ok()
}

/// `(spp, measure)` of the snapshots with a positive, finite measure: what a
/// log axis can show (every snapshot holds at least one sample per pixel).
fn plotted_points(snapshots: &[Snapshot], measure: Measure) -> Vec<(f64, f64)> {
    snapshots
        .iter()
        .map(|s| (f64::from(s.spp), measure.of(s)))
        .filter(|&(_, y)| y > 0.0 && y.is_finite())
        .collect()
}

/// Distinct colours (Tableau 10), one per strategy.
const PALETTE: [RGBColor; 10] = [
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

/// Pixel size of the plot: two panels side by side and the legend.
const SIZE: (u32, u32) = (1400, 520);

/// Writes the convergence plot of `series` to `png` and `svg`, titled `title`.
pub fn write_convergence(series: &[Series<'_>], title: &str, png: &Path, svg: &Path) -> Result<()> {
    register_font();
    let mut picture = Picture::filled(SIZE.0, SIZE.1, [255; 3]);
    {
        let root = BitMapBackend::with_buffer(&mut picture.rgb, SIZE).into_drawing_area();
        draw(&root, series, title)
            .map_err(|e| anyhow::anyhow!("{}: cannot draw the plot: {e}", png.display()))?;
    }
    picture.write_png(png)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        draw(&root, series, title)
            .map_err(|e| anyhow::anyhow!("{}: cannot draw the plot: {e}", svg.display()))?;
    }
    std::fs::write(svg, text).with_context(|| format!("{}: cannot write", svg.display()))
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[Series<'_>],
    title: &str,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 20))?;
    let (width, _) = root.dim_in_pixel();
    let (plots, legend_area) = root.split_horizontally(width.saturating_sub(LEGEND_WIDTH));
    let (plots_width, _) = plots.dim_in_pixel();
    let (left, right) = plots.split_horizontally(plots_width / 2);
    panel(&left, series, Measure::Rmse)?;
    panel(&right, series, Measure::RelMse)?;
    legend(&legend_area, series)?;
    root.present()
}

/// Width of the legend at the right of both panels.
const LEGEND_WIDTH: u32 = 300;

/// One entry per strategy — its colour, name and both fitted slopes — and the guides.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series<'_>],
) -> DrawResult<DB> {
    let name_font = ("sans-serif", 14).into_font().style(FontStyle::Bold);
    let slope_font = ("sans-serif", 12).into_font();
    let show = |s: Option<f64>| s.map_or_else(|| "-".to_owned(), |s| format!("{s:+.2}"));
    let mut y = 50;
    area.draw(&Text::new(
        "fitted log-log slopes",
        (10, y - 28),
        ("sans-serif", 14),
    ))?;
    for (i, s) in series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        area.draw(&PathElement::new(
            vec![(10, y + 8), (38, y + 8)],
            colour.stroke_width(3),
        ))?;
        area.draw(&Circle::new((24, y + 8), 3, colour.filled()))?;
        area.draw(&Text::new(s.name.to_owned(), (46, y), name_font.clone()))?;
        let slopes = format!(
            "RMSE {}   relMSE {}",
            show(slope(s.snapshots, Measure::Rmse)),
            show(slope(s.snapshots, Measure::RelMse))
        );
        area.draw(&Text::new(slopes, (46, y + 18), slope_font.clone()))?;
        y += 42;
    }
    let grey = RGBColor(90, 90, 90);
    area.draw(&DashedPathElement::new(
        vec![(10, y + 8), (38, y + 8)],
        8,
        5,
        grey.stroke_width(1),
    ))?;
    area.draw(&Text::new(
        "unbiased: N^-1/2 (RMSE),",
        (46, y),
        slope_font.clone(),
    ))?;
    area.draw(&Text::new("N^-1 (relMSE)", (46, y + 16), slope_font))?;
    Ok(())
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series<'_>],
    measure: Measure,
) -> DrawResult<DB> {
    let points = |s: &Series<'_>| plotted_points(s.snapshots, measure);
    let all: Vec<(f64, f64)> = series.iter().flat_map(points).collect();
    let max_spp = all.iter().map(|p| p.0).fold(2.0f64, f64::max);
    let (mut lo, mut hi) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    // The guide from the geometric mean of the series' values at 1 spp.
    let k = measure.ideal_slope();
    let starts: Vec<f64> = series
        .iter()
        .filter_map(|s| points(s).first().map(|&(x, y)| y / x.powf(k)))
        .collect();
    let guide_at_1 = (!starts.is_empty())
        .then(|| (starts.iter().map(|v| v.ln()).sum::<f64>() / starts.len() as f64).exp());
    if let Some(a) = guide_at_1 {
        lo = lo.min(a * max_spp.powf(k));
        hi = hi.max(a);
    }
    if hi <= 0.0 || !lo.is_finite() {
        (lo, hi) = (1e-3, 1.0);
    }
    let (y0, y1) = (lo / 2.0, hi * 2.0);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} against samples per pixel", measure.label()),
            ("sans-serif", 16),
        )
        .margin(14)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(
            (1.0f64..max_spp * 1.3).log_scale().base(2.0),
            (y0..y1).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("samples per pixel")
        .y_desc(measure.label())
        // Few enough key points that plotters puts them at the powers of the
        // bases only (more would add 2·10^k … 10·10^k, repeating 10^(k+1)).
        .x_labels(10)
        .y_labels(8)
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.12))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()?;
    for (i, s) in series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let data = points(s);
        chart.draw_series(LineSeries::new(
            data.iter().copied(),
            colour.stroke_width(2),
        ))?;
        chart.draw_series(data.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    if let Some(a) = guide_at_1 {
        let guide = [(1.0, a), (max_spp, a * max_spp.powf(k))];
        let grey = RGBColor(90, 90, 90);
        chart.draw_series(DashedLineSeries::new(guide, 8, 5, grey.stroke_width(1)))?;
    }
    Ok(())
}
