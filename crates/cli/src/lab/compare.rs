//! `mcrender compare`: render several variants of one scene — any `render`
//! options (`--variant NAME='OPTIONS'`), or the `--strategies` and
//! `--samplers` shorthands — with the same seeds and budget (equal spp or
//! equal time), each `--seeds K` times, measure each against one reference
//! in every region, and write the images, error heat maps on a shared scale,
//! per-pixel variance maps, the side-by-side grid, the convergence plots, the
//! tables (CSV, Markdown, JSON) and a self-contained HTML report.

use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use render::image_io::Image;
use render::integrator::Strategy;
use render::metrics;
use sampling::SamplerKind;
use serde_json::json;

use super::colormap::LogScale;
use super::convergence::{curves_csv, curves_json};
use super::curve::Curve;
use super::files::{write_exr_and_png, write_text};
use super::grid::{Column, grid};
use super::heatmap::heatmap;
use super::interval::significant;
use super::picture::{Picture, preview_scale};
use super::plots::write_convergence;
use super::reference::ReferenceSource;
use super::report::{Figure, Report};
use super::session::{LabArgs, Runs, Session};
use super::table::{self, Block, Row};
use super::variant::{Variant, variants};
use crate::scene_args::SceneArgs;

/// Options of `mcrender compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Strategies to compare, comma-separated: shorthand for `--variant
    /// S='--strategy S'` each (default, without --variant: all of them).
    #[arg(long, value_delimiter = ',', value_parser = parse_strategy, value_name = "S,S,…")]
    strategies: Vec<Strategy>,
    /// Samplers to compare, comma-separated: every variant is rendered with
    /// each, named `variant+sampler` (default: the scene's, names unchanged).
    #[arg(long, value_delimiter = ',', value_parser = parse_sampler, value_name = "S,S,…")]
    samplers: Vec<SamplerKind>,
    /// A variant to compare: a name and any `render` options, e.g.
    /// `per-light='--light-allocation per-light'` or `nee-off='--integrator
    /// path --nee off'` (repeatable).
    #[arg(long = "variant", value_name = "NAME=OPTIONS", value_parser = Variant::parse_arg)]
    variants: Vec<Variant>,
    /// Equal samples: every variant renders N spp (default: the scene's spp).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    spp: Option<u32>,
    /// Equal time: every variant renders for SECONDS (`--spp` then caps it).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    time: Option<f64>,
    #[command(flatten)]
    lab: LabArgs,
    /// Exposure in stops of the PNG previews.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
}

/// A list entry of `--strategies`, spaces around it allowed.
pub fn parse_strategy(text: &str) -> Result<Strategy, String> {
    Strategy::parse(text.trim())
}

/// A list entry of `--samplers`, spaces around it allowed.
pub fn parse_sampler(text: &str) -> Result<SamplerKind, String> {
    SamplerKind::parse(text.trim())
}

/// One variant's renders and the pictures of its first run.
struct Outcome {
    runs: Runs,
    image: Image,
    errors: Vec<f64>,
    variances: Vec<f64>,
}

/// Run `mcrender compare`.
pub fn run(args: &CompareArgs) -> Result<ExitCode> {
    if !args.exposure.is_finite() {
        bail!(
            "--exposure must be a finite number of stops, got {}",
            args.exposure
        );
    }
    let variants = variants(&args.strategies, &args.samplers, &args.variants)?;
    let (session, prepared) = args
        .lab
        .start(&args.scene, &variants, args.spp, args.time)?;
    let mut outcomes = Vec::new();
    for variant in &prepared {
        let runs = session.render(variant)?;
        let first = &runs.runs[0];
        let image = first.film.mean_image();
        let errors = metrics::rel_mse_map(&image, &session.reference.image)
            .context("internal error: cannot compare with the reference")?;
        let variances = first
            .film
            .variance_of_mean_image()
            .pixels()
            .iter()
            .map(|v| f64::from(v.element_sum()) / 3.0)
            .collect();
        eprintln!(
            "mcrender: {}: {} spp in {:.2} s{}",
            variant.name,
            first.spp,
            first.seconds,
            if runs.runs.len() > 1 {
                format!(" (first of {} runs)", runs.runs.len())
            } else {
                String::new()
            }
        );
        outcomes.push(Outcome {
            runs,
            image,
            errors,
            variances,
        });
    }
    let blocks = write_results(args, &session, &outcomes)?;
    print!("{}", markdown(&session, &blocks));
    for warning in warnings(&session, &blocks) {
        eprintln!("mcrender: warning: {warning}");
    }
    let rows = &blocks[0].rows;
    if let Some(best) = table::best(rows) {
        eprintln!(
            "mcrender: lowest relMSE: {} ({:.3e}); wrote {}",
            rows[best].variant,
            rows[best].rel_mse.mean,
            args.lab.out.join("index.html").display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The tables in Markdown and the sentence saying how many runs they are.
pub fn markdown(session: &Session, blocks: &[Block]) -> String {
    format!(
        "{}\n{}\n",
        table::markdown(blocks),
        table::runs_note(session.seeds.len())
    )
}

/// The reference's noise warning and the heavy tails.
pub fn warnings(session: &Session, blocks: &[Block]) -> Vec<String> {
    let smallest = blocks[0]
        .rows
        .iter()
        .map(|r| r.rel_mse.mean)
        .fold(f64::INFINITY, f64::min);
    session
        .reference
        .noise_warning(smallest)
        .into_iter()
        .chain(table::warnings(blocks))
        .collect()
}

/// Every region's ranked rows, and every region's curves, of every
/// variant's `runs`.
pub fn measure(session: &Session, runs: &[&Runs]) -> (Vec<Block>, Vec<Vec<Curve>>) {
    let mut blocks = Vec::new();
    let mut curves = Vec::new();
    for (k, region) in session.regions.list.iter().enumerate() {
        let region_curves: Vec<Curve> = runs
            .iter()
            .map(|r| Curve::of(&r.variant.name, r.variant.sampler, &r.runs, k))
            .collect();
        let mut rows: Vec<Row> = runs
            .iter()
            .zip(&region_curves)
            .map(|(r, c)| Row::new(r, k, |i| region.contains(i), c))
            .collect();
        table::rank(&mut rows);
        blocks.push(Block {
            region: region.name.clone(),
            description: format!("{}, {} pixels", region.description, region.pixels),
            rows,
        });
        curves.push(region_curves);
    }
    (blocks, curves)
}

/// Writes every file of the comparison; returns the tables.
fn write_results(
    args: &CompareArgs,
    session: &Session,
    outcomes: &[Outcome],
) -> Result<Vec<Block>> {
    let (scene, budget, reference) = (&session.scene, session.budget, &session.reference);
    let dir = &args.lab.out;
    let runs: Vec<&Runs> = outcomes.iter().map(|o| &o.runs).collect();
    let (blocks, curves) = measure(session, &runs);
    let rows = &blocks[0].rows;
    let (width, height) = (scene.width, scene.height);
    let magnify = preview_scale(width, height);
    let scale = LogScale::spanning(outcomes.iter().flat_map(|o| o.errors.iter().copied()));
    let variance_scale =
        LogScale::spanning(outcomes.iter().flat_map(|o| o.variances.iter().copied()));
    if let ReferenceSource::Rendered { .. } = reference.source {
        write_exr_and_png(dir, "reference", &reference.image, args.exposure)?;
    }
    if let Some(picture) = session.regions.excluded_picture(width, height) {
        picture.write_png(&dir.join("emitters.png"))?;
    }
    let mut figures = Vec::new();
    for (outcome, row) in outcomes.iter().zip(rows) {
        let name = outcome.runs.variant.name.as_str();
        write_exr_and_png(dir, name, &outcome.image, args.exposure)?;
        let error = heatmap(
            &outcome.errors,
            width,
            height,
            magnify,
            &scale,
            &format!("relMSE per pixel: {name}"),
        )?;
        error.write_png(&dir.join(format!("{name}.error.png")))?;
        let variance = heatmap(
            &outcome.variances,
            width,
            height,
            magnify,
            &variance_scale,
            &format!("variance of the mean: {name}"),
        )?;
        variance.write_png(&dir.join(format!("{name}.variance.png")))?;
        figures.push(Figure {
            caption: name.to_owned(),
            lines: vec![
                outcome.runs.variant.spec.clone(),
                format!("{} spp, {} s", row.spp, significant(row.seconds.mean)),
                format!("relMSE {}", row.rel_mse.text()),
                format!("RMSE {}", row.rmse.text()),
                format!("relMSE ×{} of the best", significant(row.rel_mse_vs_best)),
            ],
            render_png: Picture::from_image(&outcome.image, args.exposure, magnify).png_bytes()?,
            error_png: Some(error.png_bytes()?),
            variance_png: Some(variance.png_bytes()?),
        });
    }
    let grid_picture = grid_picture(args, session, outcomes, rows, &scale)?;
    grid_picture.write_png(&dir.join("grid.png"))?;

    // Convergence, in the whole image.
    let (png, svg) = (dir.join("convergence.png"), dir.join("convergence.svg"));
    let title = format!("Convergence: {} ({}×{})", scene.source, width, height);
    write_convergence(&curves[0], &title, &png, &svg)?;
    write_text(&dir.join("convergence.csv"), &curves_csv(&curves[0]))?;

    // Tables.
    write_text(&dir.join("table.csv"), &table::csv(&blocks))?;
    write_text(&dir.join("table.md"), &markdown(session, &blocks))?;
    let convergence: serde_json::Map<String, serde_json::Value> = session
        .regions
        .list
        .iter()
        .zip(&curves)
        .map(|(r, c)| (r.name.clone(), curves_json(c)))
        .collect();
    let tails = table::warnings(&blocks);
    let warnings = warnings(session, &blocks);
    let document = json!({
        "scene": scene.source,
        "width": width,
        "height": height,
        "seed": args.lab.seed,
        "seeds": session.seeds,
        "runs_note": table::runs_note(session.seeds.len()),
        "mode": if budget.time.is_some() { "equal-time" } else { "equal-spp" },
        "budget": budget.describe(),
        "spp": budget.time.is_none().then_some(budget.spp),
        "time_seconds": budget.time.map(|t| t.as_secs_f64()),
        "reference": reference.json(&session.regions),
        "reference_note": reference.describe(),
        "variants": outcomes.iter().map(|o| json!({
            "name": o.runs.variant.name,
            "options": o.runs.variant.spec,
            "integrator": crate::settings_json::integrator(&o.runs.variant.integrator),
            "sampler": o.runs.variant.sampler.name(),
        })).collect::<Vec<_>>(),
        "regions_measured": session.regions.json(),
        "rows": table::json(&blocks[..1])[0]["rows"],
        "regions": table::json(&blocks),
        "convergence": convergence["image"],
        "convergence_by_region": convergence,
        "warnings": warnings,
    });
    write_text(
        &dir.join("table.json"),
        &(serde_json::to_string_pretty(&document)? + "\n"),
    )?;

    // The page.
    let mut notes = vec![
        reference.describe(),
        table::runs_note(session.seeds.len()),
        "relMSE = mean over pixels and channels of (x − ref)² / (ref² + 0.01); \
         efficiency = 1 / (relMSE · seconds); mean variance = mean over pixels and channels \
         of each pixel's variance of its mean. ⚠ marks a heavy tail (hover the row)."
            .to_owned(),
    ];
    if let Some(n) = session.regions.emitter_pixels {
        notes.push(format!(
            "--exclude-emitters: the {n} pixels that see a light directly (white in emitters.png) are left out of every figure."
        ));
    }
    let report = Report {
        title: format!("Estimator comparison: {}", scene.source),
        facts: vec![
            ("scene".into(), scene.source.clone()),
            ("film".into(), format!("{width}×{height}")),
            ("budget".into(), budget.describe()),
            ("seeds".into(), seeds_text(&session.seeds)),
            (
                "variants".into(),
                outcomes
                    .iter()
                    .map(|o| format!("{} = {}", o.runs.variant.name, o.runs.variant.spec))
                    .collect::<Vec<_>>()
                    .join("; "),
            ),
        ],
        notes,
        warnings: warnings
            .iter()
            .filter(|w| !tails.contains(w))
            .cloned()
            .collect(),
        tails,
        tables: blocks
            .iter()
            .map(|b| (format!("{} ({})", b.region, b.description), table::html(b)))
            .collect(),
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
    Ok(blocks)
}

/// "7" or "7 to 10 (4 runs)".
fn seeds_text(seeds: &[u64]) -> String {
    match seeds {
        [one] => one.to_string(),
        [first, .., last] => format!("{first} to {last} ({} runs)", seeds.len()),
        [] => String::new(),
    }
}

/// The grid: the reference and its colour bar first, then every variant.
fn grid_picture(
    args: &CompareArgs,
    session: &Session,
    outcomes: &[Outcome],
    rows: &[Row],
    scale: &LogScale,
) -> Result<Picture> {
    let reference = &session.reference;
    let reference_lines = match &reference.source {
        ReferenceSource::Image => vec!["given".to_owned()],
        ReferenceSource::File { path, spp } => {
            let mut lines = vec![path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            )];
            lines.extend(spp.map(|n| format!("{n} spp")));
            lines
        }
        ReferenceSource::Rendered { spp, seconds, .. } => vec![
            "rendered here".to_owned(),
            format!("{spp} spp, {} s", significant(*seconds)),
        ],
    };
    let mut columns = vec![Column {
        name: "reference".to_owned(),
        image: &reference.image,
        errors: None,
        lines: reference_lines,
    }];
    for (outcome, row) in outcomes.iter().zip(rows) {
        columns.push(Column {
            name: row.variant.clone(),
            image: &outcome.image,
            errors: Some(&outcome.errors),
            lines: vec![
                format!("{} spp, {} s", row.spp, significant(row.seconds.mean)),
                format!("relMSE {}", row.rel_mse.text()),
                format!("RMSE {}", row.rmse.text()),
                format!("relMSE ×{} of best", significant(row.rel_mse_vs_best)),
                format!(
                    "efficiency ×{} of best",
                    significant(row.efficiency_vs_best)
                ),
            ],
        });
    }
    grid(&columns, scale, args.exposure)
}
