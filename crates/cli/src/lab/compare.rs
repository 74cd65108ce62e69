//! `mcrender compare`: render several direct-lighting strategies of one scene,
//! each with one or several samplers (`--samplers`), with the same seeds and
//! budget (equal spp or equal time), measure each
//! against one reference, and write the images, error heat maps on a shared
//! scale, the side-by-side grid, the convergence plot, the table (CSV,
//! Markdown, JSON) and a self-contained HTML report.

use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use render::image_io::Image;
use render::integrator::Strategy;
use render::metrics;
use sampling::SamplerKind;
use serde_json::json;

use super::colormap::LogScale;
use super::convergence::series_csv;
use super::files::{write_exr_and_png, write_text};
use super::grid::{Column, grid};
use super::heatmap::heatmap;
use super::picture::{Picture, preview_scale};
use super::plots::{Measure, Series, slope, write_convergence};
use super::progressive::Progressive;
use super::reference::ReferenceSource;
use super::report::{Figure, Report};
use super::session::{LabArgs, Session, Technique};
use super::table::{self, Row};
use crate::scene_args::SceneArgs;

/// Options of `mcrender compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Strategies to compare, comma-separated (default: all of them).
    #[arg(long, value_delimiter = ',', value_parser = Strategy::parse, value_name = "S,S,…")]
    strategies: Vec<Strategy>,
    /// Samplers to compare, comma-separated: every strategy is rendered with
    /// each, named `strategy+sampler` (default: independent, names unchanged).
    #[arg(long, value_delimiter = ',', value_parser = SamplerKind::parse, value_name = "S,S,…")]
    samplers: Vec<SamplerKind>,
    /// Equal samples: every strategy renders N spp (default: the scene's spp).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    spp: Option<u32>,
    /// Equal time: every strategy renders for SECONDS (`--spp` then caps it).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    time: Option<f64>,
    #[command(flatten)]
    lab: LabArgs,
    /// Exposure in stops of the PNG previews.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
}

/// One technique's render and its measurements.
struct Outcome {
    technique: Technique,
    render: Progressive,
    image: Image,
    errors: Vec<f64>,
}

/// The strategies asked for, checked for duplicates; all of them by default.
pub fn strategies(list: &[Strategy]) -> Result<Vec<Strategy>> {
    if list.is_empty() {
        return Ok(Strategy::ALL.to_vec());
    }
    for (i, s) in list.iter().enumerate() {
        if list[..i].contains(s) {
            bail!("--strategies: {} is listed twice", s.name());
        }
    }
    Ok(list.to_vec())
}

/// The samplers asked for, checked for duplicates (empty: the default).
fn samplers(list: &[SamplerKind]) -> Result<&[SamplerKind]> {
    for (i, s) in list.iter().enumerate() {
        if list[..i].contains(s) {
            bail!("--samplers: {} is listed twice", s.name());
        }
    }
    Ok(list)
}

/// Run `mcrender compare`.
pub fn run(args: &CompareArgs) -> Result<ExitCode> {
    if !args.exposure.is_finite() {
        bail!(
            "--exposure must be a finite number of stops, got {}",
            args.exposure
        );
    }
    let techniques = Technique::product(&strategies(&args.strategies)?, samplers(&args.samplers)?);
    let session = args.lab.start(&args.scene, args.spp, args.time)?;
    let mut outcomes = Vec::new();
    for technique in techniques {
        let render = session.render(&technique)?;
        let image = render.film.mean_image();
        let errors = metrics::rel_mse_map(&image, &session.reference.image)
            .context("internal error: cannot compare with the reference")?;
        eprintln!(
            "mcrender: {}: {} spp in {:.2} s",
            technique.name, render.spp, render.seconds
        );
        outcomes.push(Outcome {
            technique,
            render,
            image,
            errors,
        });
    }
    let rows = write_results(args, &session, &outcomes)?;
    print!("{}", table::markdown(&rows));
    if let Some(best) = table::best(&rows) {
        eprintln!(
            "mcrender: lowest relMSE: {} ({:.3e}); wrote {}",
            rows[best].strategy,
            rows[best].rel_mse,
            args.lab.out.join("index.html").display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The table rows, ranked.
fn rows(outcomes: &[Outcome]) -> Vec<Row> {
    let mut rows: Vec<Row> = outcomes
        .iter()
        .map(|o| row(&o.technique.name, &o.render))
        .collect();
    table::rank(&mut rows);
    rows
}

/// The table row of the render `render` named `name` (its ratios to the best
/// still to fill by [`table::rank`]).
pub fn row(name: &str, render: &Progressive) -> Row {
    let last = render
        .snapshots
        .last()
        .map(|s| s.metrics)
        .unwrap_or_default();
    let variance = render.film.variance_of_mean_image().mean();
    Row::new(
        name,
        render.spp,
        render.seconds,
        render.rays,
        last.rmse.overall,
        last.rel_mse.overall,
        variance.element_sum() / 3.0,
        (
            slope(&render.snapshots, Measure::Rmse),
            slope(&render.snapshots, Measure::RelMse),
        ),
    )
}

/// Writes every file of the comparison; returns the table.
fn write_results(args: &CompareArgs, session: &Session, outcomes: &[Outcome]) -> Result<Vec<Row>> {
    let (scene, budget, reference) = (&session.scene, session.budget, &session.reference);
    let dir = &args.lab.out;
    let rows = rows(outcomes);
    let (width, height) = (scene.width, scene.height);
    let magnify = preview_scale(width, height);
    let scale = LogScale::spanning(outcomes.iter().flat_map(|o| o.errors.iter().copied()));
    if let ReferenceSource::Rendered { .. } = reference.source {
        write_exr_and_png(dir, "reference", &reference.image, args.exposure)?;
    }
    let mut figures = Vec::new();
    for outcome in outcomes {
        let name = outcome.technique.name.as_str();
        write_exr_and_png(dir, name, &outcome.image, args.exposure)?;
        let picture = heatmap(
            &outcome.errors,
            width,
            height,
            magnify,
            &scale,
            &format!("relMSE per pixel: {name}"),
        )?;
        let path = dir.join(format!("{name}.error.png"));
        picture.write_png(&path)?;
        figures.push(Figure {
            caption: name.to_owned(),
            render_png: Picture::from_image(&outcome.image, args.exposure, magnify).png_bytes()?,
            error_png: Some(picture.png_bytes()?),
        });
    }

    // The grid: the reference and its colour bar first, then every strategy.
    let reference_lines = match &reference.source {
        ReferenceSource::File(path) => vec![path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )],
        ReferenceSource::Rendered {
            strategy,
            spp,
            seconds,
            ..
        } => vec![
            format!("{} (rendered)", strategy.name()),
            format!("{spp} spp, {seconds:.2} s"),
        ],
    };
    let mut columns = vec![Column {
        name: "reference".to_owned(),
        image: &reference.image,
        errors: None,
        lines: reference_lines,
    }];
    for (outcome, row) in outcomes.iter().zip(&rows) {
        columns.push(Column {
            name: row.strategy.clone(),
            image: &outcome.image,
            errors: Some(&outcome.errors),
            lines: vec![
                format!("{} spp, {:.2} s", row.spp, row.seconds),
                format!("relMSE {:.3e}", row.rel_mse),
                format!("RMSE {:.3e}", row.rmse),
                format!("relMSE ×{:.3} of best", row.rel_mse_vs_best),
                format!("efficiency ×{:.3} of best", row.efficiency_vs_best),
            ],
        });
    }
    let grid_picture = grid(&columns, &scale, args.exposure)?;
    grid_picture.write_png(&dir.join("grid.png"))?;

    // Convergence.
    let series: Vec<Series<'_>> = outcomes
        .iter()
        .map(|o| Series {
            name: &o.technique.name,
            snapshots: &o.render.snapshots,
        })
        .collect();
    let (png, svg) = (dir.join("convergence.png"), dir.join("convergence.svg"));
    let title = format!("Convergence: {} ({}×{})", scene.source, width, height);
    write_convergence(&series, &title, &png, &svg)?;
    write_text(&dir.join("convergence.csv"), &series_csv(&series))?;

    // Tables.
    write_text(&dir.join("table.csv"), &table::csv(&rows))?;
    write_text(&dir.join("table.md"), &table::markdown(&rows))?;
    let convergence: serde_json::Map<String, serde_json::Value> = series
        .iter()
        .map(|s| {
            (
                s.name.to_owned(),
                super::convergence::series_json(s.snapshots),
            )
        })
        .collect();
    let document = json!({
        "scene": scene.source,
        "width": width,
        "height": height,
        "seed": args.lab.seed,
        "mode": if budget.time.is_some() { "equal-time" } else { "equal-spp" },
        "budget": budget.describe(),
        "spp": budget.time.is_none().then_some(budget.spp),
        "time_seconds": budget.time.map(|t| t.as_secs_f64()),
        "reference": reference.json(),
        "reference_note": reference.describe(),
        "rows": table::json(&rows),
        "convergence": convergence,
    });
    write_text(
        &dir.join("table.json"),
        &(serde_json::to_string_pretty(&document)? + "\n"),
    )?;

    // The page.
    let report = Report {
        title: format!("Estimator comparison: {}", scene.source),
        facts: vec![
            ("scene".into(), scene.source.clone()),
            ("film".into(), format!("{width}×{height}")),
            ("budget".into(), budget.describe()),
            ("seed".into(), args.lab.seed.to_string()),
            (
                "strategies".into(),
                outcomes
                    .iter()
                    .map(|o| o.technique.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
        ],
        notes: vec![
            reference.describe(),
            "relMSE = mean over pixels and channels of (x − ref)² / (ref² + 0.01); \
             efficiency = 1 / (relMSE · seconds); mean variance = mean over pixels and channels \
             of each pixel's variance of its mean."
                .to_owned(),
        ],
        table_html: table::html(&rows),
        grid_png: Some(grid_picture.png_bytes()?),
        convergence_svg: Some(
            std::fs::read_to_string(&svg)
                .with_context(|| format!("{}: cannot read", svg.display()))?,
        ),
        reference_png: Some(
            Picture::from_image(&reference.image, args.exposure, magnify).png_bytes()?,
        ),
        figures,
    };
    write_text(&dir.join("index.html"), &super::report::html(&report))?;
    Ok(rows)
}
