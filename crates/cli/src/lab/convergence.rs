//! `mcrender convergence`: one strategy's error against samples per pixel —
//! one progressive render measured at spp 1, 2, 4, … up to `--max-spp` —
//! as CSV, JSON (with the fitted slopes) and a log-log plot.

use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;
use render::integrator::Strategy;
use sampling::SamplerKind;
use serde_json::{Value, json};

use super::files::{write_exr_and_png, write_text};
use super::plots::{Measure, Series, slope, write_convergence};
use super::progressive::Snapshot;
use super::reference::ReferenceSource;
use super::session::{LabArgs, Technique};
use crate::scene_args::SceneArgs;

/// Options of `mcrender convergence`.
#[derive(Args, Debug)]
pub struct ConvergenceArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// The direct-lighting strategy.
    #[arg(long, value_parser = Strategy::parse)]
    strategy: Strategy,
    /// The sampler (default: independent); when given, the series is named `strategy+sampler`.
    #[arg(long, value_parser = SamplerKind::parse)]
    sampler: Option<SamplerKind>,
    /// The last samples-per-pixel count (the series is 1, 2, 4, … and this).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    max_spp: u32,
    #[command(flatten)]
    lab: LabArgs,
}

/// The series as CSV: `strategy,spp,seconds,rays,rmse,relmse`.
pub fn series_csv(series: &[Series<'_>]) -> String {
    let mut out = String::from("strategy,spp,seconds,rays,rmse,relmse\n");
    for s in series {
        for p in s.snapshots {
            out += &format!(
                "{},{},{:.6},{},{:.6e},{:.6e}\n",
                s.name, p.spp, p.seconds, p.rays, p.metrics.rmse.overall, p.metrics.rel_mse.overall
            );
        }
    }
    out
}

/// One series as JSON: its points and fitted slopes.
pub fn series_json(snapshots: &[Snapshot]) -> Value {
    json!({
        "rmse_slope": slope(snapshots, Measure::Rmse),
        "relmse_slope": slope(snapshots, Measure::RelMse),
        "points": snapshots.iter().map(|p| json!({
            "spp": p.spp,
            "seconds": p.seconds,
            "rays": p.rays,
            "rmse": p.metrics.rmse.overall,
            "relmse": p.metrics.rel_mse.overall,
            "mae": p.metrics.mae.overall,
        })).collect::<Vec<_>>(),
    })
}

/// Run `mcrender convergence`.
pub fn run(args: &ConvergenceArgs) -> Result<ExitCode> {
    if args.max_spp == 0 {
        bail!("--max-spp must be at least 1");
    }
    let session = args.lab.start(&args.scene, Some(args.max_spp), None)?;
    let technique = Technique::new(
        args.strategy,
        args.sampler.unwrap_or_default(),
        args.sampler.is_some(),
    );
    let render = session.render(&technique)?;
    let (scene, reference) = (&session.scene, &session.reference);
    let dir = &args.lab.out;
    let name = technique.name.as_str();
    write_exr_and_png(dir, name, &render.film.mean_image(), 0.0)?;
    if let ReferenceSource::Rendered { .. } = reference.source {
        write_exr_and_png(dir, "reference", &reference.image, 0.0)?;
    }
    let series = [Series {
        name,
        snapshots: &render.snapshots,
    }];
    write_text(&dir.join("convergence.csv"), &series_csv(&series))?;
    let title = format!(
        "Convergence of {name}: {} ({}×{})",
        scene.source, scene.width, scene.height
    );
    write_convergence(
        &series,
        &title,
        &dir.join("convergence.png"),
        &dir.join("convergence.svg"),
    )?;
    let document = json!({
        "scene": scene.source,
        "width": scene.width,
        "height": scene.height,
        "seed": args.lab.seed,
        "strategy": args.strategy.name(),
        "sampler": technique.sampler.name(),
        "reference": reference.json(),
        "reference_note": reference.describe(),
        "series": series_json(&render.snapshots),
    });
    write_text(
        &dir.join("convergence.json"),
        &(serde_json::to_string_pretty(&document)? + "\n"),
    )?;
    print!("{}", series_csv(&series));
    let show = |s: Option<f64>| s.map_or_else(|| "-".to_owned(), |s| format!("{s:+.3}"));
    eprintln!(
        "mcrender: {name}: fitted slopes: RMSE {} (ideal −0.5), relMSE {} (ideal −1); wrote {}",
        show(slope(&render.snapshots, Measure::Rmse)),
        show(slope(&render.snapshots, Measure::RelMse)),
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}
