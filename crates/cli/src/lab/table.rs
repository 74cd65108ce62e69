//! The comparison table — one block per region (the whole image first), one
//! row per variant — as CSV, Markdown, JSON and HTML.
//!
//! Efficiency is `1 / (relMSE · seconds)`: for an unbiased estimator relMSE
//! falls as 1/time, so the product is the budget-independent cost of a given
//! error, and `efficiency / best efficiency` is the fraction of the best
//! variant's work this one gets done per second. With several seeds every
//! error figure is the mean over the runs with its 95 % interval; with one,
//! the table says the figures are one run. CSV and JSON carry every digit;
//! Markdown and HTML show 3 significant digits.

use std::fmt::Write;

use serde_json::{Value, json};

use super::curve::{Curve, Measure};
use super::interval::{Interval, significant};
use super::session::Runs;
use super::tails::{Tail, tails};

/// One variant's numbers in one region.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The variant.
    pub variant: String,
    /// Samples per pixel rendered (the first run's).
    pub spp: u32,
    /// Render-loop seconds.
    pub seconds: Interval,
    /// Rays traced (the first run's).
    pub rays: u64,
    /// Overall RMSE against the reference.
    pub rmse: Interval,
    /// Overall relMSE against the reference.
    pub rel_mse: Interval,
    /// Mean over the region's pixels and channels of the variance of the
    /// pixel mean (the first run's film).
    pub mean_variance: f64,
    /// `1 / (relMSE · seconds)`, per run.
    pub efficiency: Interval,
    /// `relMSE / best relMSE` (1 for the best, larger is worse).
    pub rel_mse_vs_best: f64,
    /// `efficiency / best efficiency` (1 for the best, smaller is worse).
    pub efficiency_vs_best: f64,
    /// The fitted log-log slope of RMSE against spp.
    pub rmse_slope: Option<f64>,
    /// The fitted log-log slope of relMSE against spp.
    pub rel_mse_slope: Option<f64>,
    /// Signs of heavy tails.
    pub tails: Vec<Tail>,
}

/// One region's rows, ranked.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// The region's name.
    pub region: String,
    /// What the region is.
    pub description: String,
    /// The rows.
    pub rows: Vec<Row>,
}

impl Row {
    /// The row of `runs` in `region` (whose pixels `contains` accepts), its
    /// curve over the runs `curve`; the ratios are filled by [`rank`].
    pub fn new(
        runs: &Runs,
        region: usize,
        contains: impl Fn(usize) -> bool,
        curve: &Curve,
    ) -> Self {
        let first = &runs.runs[0];
        let last = |r: &super::progressive::Progressive| r.snapshots.last().cloned();
        let finals: Vec<_> = runs.runs.iter().filter_map(last).collect();
        let variance = first.film.variance_of_mean_image();
        let (mut sum, mut count) = (0.0f64, 0usize);
        for (i, v) in variance.pixels().iter().enumerate() {
            if contains(i) {
                sum += f64::from(v.element_sum());
                count += 3;
            }
        }
        Self {
            variant: runs.variant.name.clone(),
            spp: first.spp,
            seconds: Interval::of(runs.runs.iter().map(|r| r.seconds)),
            rays: first.rays,
            rmse: Interval::of(finals.iter().map(|s| s.rmse(region))),
            rel_mse: Interval::of(finals.iter().map(|s| s.rel_mse(region))),
            mean_variance: sum / count.max(1) as f64,
            efficiency: Interval::of(
                finals
                    .iter()
                    .zip(&runs.runs)
                    .map(|(s, r)| 1.0 / (s.rel_mse(region) * r.seconds)),
            ),
            rel_mse_vs_best: f64::NAN,
            efficiency_vs_best: f64::NAN,
            rmse_slope: curve.slope(Measure::Rmse),
            rel_mse_slope: curve.slope(Measure::RelMse),
            tails: tails(&runs.runs, curve, region),
        }
    }
}

/// Fills each row's ratios to the best relMSE and the best efficiency (of the means).
pub fn rank(rows: &mut [Row]) {
    let best_error = rows
        .iter()
        .map(|r| r.rel_mse.mean)
        .fold(f64::INFINITY, f64::min);
    let best_efficiency = rows.iter().map(|r| r.efficiency.mean).fold(0.0, f64::max);
    for row in rows {
        row.rel_mse_vs_best = row.rel_mse.mean / best_error;
        row.efficiency_vs_best = row.efficiency.mean / best_efficiency;
    }
}

/// The index of the row with the lowest relMSE.
pub fn best(rows: &[Row]) -> Option<usize> {
    rows.iter()
        .enumerate()
        .min_by(|a, b| a.1.rel_mse.mean.total_cmp(&b.1.rel_mse.mean))
        .map(|(i, _)| i)
}

const HEADER: [&str; 16] = [
    "region",
    "variant",
    "spp",
    "seconds",
    "rays",
    "rmse",
    "rmse_ci95",
    "relmse",
    "relmse_ci95",
    "mean_variance",
    "efficiency",
    "efficiency_ci95",
    "relmse_vs_best",
    "efficiency_vs_best",
    "rmse_slope",
    "relmse_slope",
];

/// Headings of the Markdown and HTML tables.
const TITLES: [&str; 12] = [
    "variant",
    "spp",
    "seconds",
    "rays",
    "RMSE",
    "relMSE",
    "mean variance",
    "efficiency 1/(relMSE·s)",
    "relMSE / best",
    "efficiency / best",
    "RMSE slope",
    "relMSE slope",
];

/// A slope, or what makes it meaningless.
fn slope_text(slope: Option<f64>, tails: &[Tail]) -> String {
    match slope {
        None => "-".to_owned(),
        Some(_) if tails.iter().any(|t| matches!(t, Tail::Flat { .. })) => "heavy tail".into(),
        Some(s) => format!("{s:.2}"),
    }
}

/// The Markdown and HTML cells of a row: 3 significant digits.
fn cells(row: &Row) -> [String; 12] {
    let flagged = if row.tails.is_empty() { "" } else { " ⚠" };
    [
        format!("{}{flagged}", row.variant),
        row.spp.to_string(),
        row.seconds.text(),
        row.rays.to_string(),
        row.rmse.text(),
        row.rel_mse.text(),
        significant(row.mean_variance),
        row.efficiency.text(),
        significant(row.rel_mse_vs_best),
        significant(row.efficiency_vs_best),
        slope_text(row.rmse_slope, &row.tails),
        slope_text(row.rel_mse_slope, &row.tails),
    ]
}

/// The sentence under a table saying how many runs its figures are.
pub fn runs_note(runs: usize) -> String {
    if runs > 1 {
        format!(
            "RMSE, relMSE, seconds and efficiency: mean ± half-width of the 95 % confidence \
             interval over {runs} runs with independent seeds (Student's t, {} degrees of freedom).",
            runs - 1
        )
    } else {
        "One run: each figure is one estimate, without its spread (`--seeds K` renders every \
         variant K times and gives 95 % intervals)."
            .to_owned()
    }
}

/// The tables as CSV with a header line: one line per region and variant,
/// `*_ci95` empty for one run.
pub fn csv(blocks: &[Block]) -> String {
    let mut out = HEADER.join(",") + "\n";
    let half = |i: &Interval| {
        i.half_width
            .map_or_else(String::new, |h| format!("{h:.6e}"))
    };
    let slope = |s: Option<f64>| s.map_or_else(|| "-".to_owned(), |s| format!("{s:.3}"));
    for block in blocks {
        for r in &block.rows {
            let fields = [
                block.region.clone(),
                r.variant.clone(),
                r.spp.to_string(),
                format!("{:.4}", r.seconds.mean),
                r.rays.to_string(),
                format!("{:.6e}", r.rmse.mean),
                half(&r.rmse),
                format!("{:.6e}", r.rel_mse.mean),
                half(&r.rel_mse),
                format!("{:.6e}", r.mean_variance),
                format!("{:.6e}", r.efficiency.mean),
                half(&r.efficiency),
                format!("{:.4}", r.rel_mse_vs_best),
                format!("{:.4}", r.efficiency_vs_best),
                slope(r.rmse_slope),
                slope(r.rel_mse_slope),
            ];
            out += &(fields.join(",") + "\n");
        }
    }
    out
}

/// The tables in Markdown: a heading per region after the first.
pub fn markdown(blocks: &[Block]) -> String {
    let mut out = String::new();
    for (k, block) in blocks.iter().enumerate() {
        if k > 0 {
            let _ = writeln!(out, "\n{} ({}):\n", block.region, block.description);
        }
        let _ = writeln!(out, "| {} |", TITLES.join(" | "));
        let _ = writeln!(
            out,
            "|{}",
            (0..TITLES.len())
                .map(|i| if i == 0 { "---|" } else { "---:|" })
                .collect::<String>()
        );
        for row in &block.rows {
            let _ = writeln!(out, "| {} |", cells(row).join(" | "));
        }
    }
    out
}

/// The heavy-tail warnings of every row, `variant (region): sentence`.
pub fn warnings(blocks: &[Block]) -> Vec<String> {
    blocks
        .iter()
        .flat_map(|b| {
            b.rows.iter().flat_map(move |r| {
                r.tails
                    .iter()
                    .map(move |t| format!("{} ({}): {}", r.variant, b.region, t.describe()))
            })
        })
        .collect()
}

/// One region's table as HTML (`<table>` only).
pub fn html(block: &Block) -> String {
    let mut out = String::from("<table>\n<thead><tr>");
    for title in TITLES {
        let _ = write!(out, "<th>{}</th>", super::report::escape(title));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    let best = best(&block.rows);
    for (i, row) in block.rows.iter().enumerate() {
        let class = match (Some(i) == best, row.tails.is_empty()) {
            (true, _) => " class=\"best\"",
            (false, false) => " class=\"tail\"",
            (false, true) => "",
        };
        let title = if row.tails.is_empty() {
            String::new()
        } else {
            let text: Vec<String> = row.tails.iter().map(Tail::describe).collect();
            format!(" title=\"{}\"", super::report::escape(&text.join(" ")))
        };
        let _ = write!(out, "<tr{class}{title}>");
        for cell in cells(row) {
            let _ = write!(out, "<td>{}</td>", super::report::escape(&cell));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// An interval as JSON: the mean, and its half-width (`null` for one run).
fn interval_json(i: &Interval) -> (Value, Value) {
    (json!(i.mean), json!(i.half_width))
}

/// The blocks as JSON (non-finite numbers become `null`): each row with
/// `relmse` (the mean) and `relmse_ci95` (the half-width, `null` for one run).
pub fn json(blocks: &[Block]) -> Value {
    Value::Array(
        blocks
            .iter()
            .map(|b| {
                json!({
                    "region": b.region,
                    "description": b.description,
                    "rows": b.rows.iter().map(row_json).collect::<Vec<_>>(),
                })
            })
            .collect(),
    )
}

/// One row as JSON.
pub fn row_json(r: &Row) -> Value {
    let (rmse, rmse_ci) = interval_json(&r.rmse);
    let (rel, rel_ci) = interval_json(&r.rel_mse);
    let (eff, eff_ci) = interval_json(&r.efficiency);
    let (seconds, seconds_ci) = interval_json(&r.seconds);
    json!({
        "variant": r.variant,
        "spp": r.spp,
        "seconds": seconds,
        "seconds_ci95": seconds_ci,
        "rays": r.rays,
        "rmse": rmse,
        "rmse_ci95": rmse_ci,
        "relmse": rel,
        "relmse_ci95": rel_ci,
        "mean_variance": r.mean_variance,
        "efficiency": eff,
        "efficiency_ci95": eff_ci,
        "relmse_vs_best": r.rel_mse_vs_best,
        "efficiency_vs_best": r.efficiency_vs_best,
        "rmse_slope": r.rmse_slope,
        "relmse_slope": r.rel_mse_slope,
        "heavy_tails": r.tails.iter().map(Tail::describe).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(name: &str, rel_mse: f64, seconds: f64) -> Row {
        let one = |v| Interval::of([v]);
        Row {
            variant: name.into(),
            spp: 4,
            seconds: one(seconds),
            rays: 10,
            rmse: one(rel_mse.sqrt()),
            rel_mse: one(rel_mse),
            mean_variance: 0.01,
            efficiency: one(1.0 / (rel_mse * seconds)),
            rel_mse_vs_best: f64::NAN,
            efficiency_vs_best: f64::NAN,
            rmse_slope: Some(-0.5),
            rel_mse_slope: None,
            tails: Vec::new(),
        }
    }

    #[test]
    fn ranks_and_formats() {
        let mut rows = vec![row("a", 0.5, 2.0), row("b", 0.05, 1.0)];
        rank(&mut rows);
        assert_eq!(best(&rows), Some(1));
        assert_eq!(rows[1].rel_mse_vs_best, 1.0);
        assert_eq!(rows[0].rel_mse_vs_best, 10.0);
        assert_eq!(rows[0].efficiency_vs_best, 0.05);
        let blocks = [Block {
            region: "image".into(),
            description: "all".into(),
            rows,
        }];
        let csv = csv(&blocks);
        assert_eq!(csv.lines().count(), 3);
        assert!(csv.lines().all(|l| l.split(',').count() == HEADER.len()));
        assert_eq!(markdown(&blocks).lines().count(), 4);
        assert!(markdown(&blocks).contains("| 0.500 |"));
        assert!(html(&blocks[0]).contains("class=\"best\""));
        assert_eq!(json(&blocks)[0]["rows"][0]["relmse_slope"], Value::Null);
        assert_eq!(json(&blocks)[0]["rows"][0]["relmse_ci95"], Value::Null);
    }
}
