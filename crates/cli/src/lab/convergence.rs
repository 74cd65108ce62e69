//! `mcrender convergence`: the error of one strategy (`--strategy S
//! [--sampler K]`) or of any variants (`--variant NAME='OPTIONS'`) against
//! samples per pixel — one progressive render each (per seed), measured at
//! spp 1, 2, 4, … up to `--max-spp` — as CSV, JSON (with the fitted slopes
//! and heavy-tail signs) and log-log plots.

use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;
use render::integrator::Strategy;
use sampling::SamplerKind;
use serde_json::{Value, json};

use super::curve::{Curve, Measure};
use super::files::{write_exr_and_png, write_text};
use super::plots::write_convergence;
use super::reference::ReferenceSource;
use super::session::LabArgs;
use super::tails::tails;
use super::variant::Variant;
use crate::scene_args::SceneArgs;

/// Options of `mcrender convergence`.
#[derive(Args, Debug)]
pub struct ConvergenceArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// The direct-lighting strategy (shorthand for `--variant S='--strategy S'`).
    #[arg(long, value_parser = super::compare::parse_strategy)]
    strategy: Option<Strategy>,
    /// The sampler of `--strategy` (default: the scene's); when given, the
    /// series is named `strategy+sampler`.
    #[arg(long, value_parser = super::compare::parse_sampler, requires = "strategy")]
    sampler: Option<SamplerKind>,
    /// A variant: a name and any `render` options (repeatable; see `compare`).
    #[arg(long = "variant", value_name = "NAME=OPTIONS", value_parser = Variant::parse_arg)]
    variants: Vec<Variant>,
    /// The last samples-per-pixel count (the series is 1, 2, 4, … and this).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    max_spp: u32,
    #[command(flatten)]
    lab: LabArgs,
}

/// The curves as CSV: `variant,spp,seconds,rays,rmse,relmse` and the
/// half-widths of the 95 % intervals (empty for one run).
pub fn curves_csv(curves: &[Curve]) -> String {
    let mut out = String::from("variant,spp,seconds,rays,rmse,relmse,rmse_ci95,relmse_ci95\n");
    let half = |h: Option<f64>| h.map_or_else(String::new, |h| format!("{h:.6e}"));
    for c in curves {
        for p in &c.points {
            out += &format!(
                "{},{},{:.6},{:.0},{:.6e},{:.6e},{},{}\n",
                c.name,
                p.spp,
                p.seconds,
                p.rays,
                p.rmse.mean,
                p.rel_mse.mean,
                half(p.rmse.half_width),
                half(p.rel_mse.half_width)
            );
        }
    }
    out
}

/// Curves as JSON: for each, its points and fitted slopes.
pub fn curves_json(curves: &[Curve]) -> Value {
    Value::Object(
        curves
            .iter()
            .map(|c| (c.name.clone(), curve_json(c)))
            .collect(),
    )
}

/// One curve as JSON.
fn curve_json(c: &Curve) -> Value {
    json!({
        "rmse_slope": c.slope(Measure::Rmse),
        "relmse_slope": c.slope(Measure::RelMse),
        "points": c.points.iter().map(|p| json!({
            "spp": p.spp,
            "seconds": p.seconds,
            "rays": p.rays,
            "rmse": p.rmse.mean,
            "rmse_ci95": p.rmse.half_width,
            "relmse": p.rel_mse.mean,
            "relmse_ci95": p.rel_mse.half_width,
            "mae": p.mae.mean,
        })).collect::<Vec<_>>(),
    })
}

/// Run `mcrender convergence`.
pub fn run(args: &ConvergenceArgs) -> Result<ExitCode> {
    if args.max_spp == 0 {
        bail!("--max-spp must be at least 1");
    }
    let mut variants = Vec::new();
    if let Some(strategy) = args.strategy {
        let variant = Variant::strategy(strategy);
        variants.push(match args.sampler {
            Some(sampler) => variant.with_sampler(sampler)?,
            None => variant,
        });
    }
    variants.extend(args.variants.iter().cloned());
    if variants.is_empty() {
        bail!("convergence needs --strategy S or --variant NAME='OPTIONS'");
    }
    for (i, v) in variants.iter().enumerate() {
        if variants[..i].iter().any(|w| w.name == v.name) {
            bail!("variant {} is given twice", v.name);
        }
    }
    let (session, prepared) = args
        .lab
        .start(&args.scene, &variants, Some(args.max_spp), None)?;
    let (scene, reference) = (&session.scene, &session.reference);
    let dir = &args.lab.out;
    let mut curves = Vec::new();
    let mut series = Vec::new();
    for variant in &prepared {
        let runs = session.render(variant)?;
        write_exr_and_png(dir, &variant.name, &runs.runs[0].film.mean_image(), 0.0)?;
        let curve = Curve::of(&variant.name, variant.sampler, &runs.runs, 0);
        let found = tails(&runs.runs, &curve, 0);
        for tail in &found {
            eprintln!("mcrender: warning: {}: {}", variant.name, tail.describe());
        }
        let mut document = curve_json(&curve);
        document["name"] = json!(variant.name);
        document["options"] = json!(variant.spec);
        document["sampler"] = json!(variant.sampler.name());
        document["heavy_tails"] = json!(found.iter().map(|t| t.describe()).collect::<Vec<_>>());
        // The other regions' curves.
        let regions: serde_json::Map<String, Value> = session
            .regions
            .list
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, r)| {
                let c = Curve::of(&variant.name, variant.sampler, &runs.runs, k);
                (r.name.clone(), curve_json(&c))
            })
            .collect();
        document["regions"] = Value::Object(regions);
        series.push(document);
        curves.push(curve);
    }
    if let ReferenceSource::Rendered { .. } = reference.source {
        write_exr_and_png(dir, "reference", &reference.image, 0.0)?;
    }
    write_text(&dir.join("convergence.csv"), &curves_csv(&curves))?;
    let names: Vec<&str> = curves.iter().map(|c| c.name.as_str()).collect();
    let title = format!(
        "Convergence of {}: {} ({}×{})",
        names.join(", "),
        scene.source,
        scene.width,
        scene.height
    );
    write_convergence(
        &curves,
        &title,
        &dir.join("convergence.png"),
        &dir.join("convergence.svg"),
    )?;
    let document = json!({
        "scene": scene.source,
        "width": scene.width,
        "height": scene.height,
        "seed": args.lab.seed,
        "seeds": session.seeds,
        "reference": reference.json(&session.regions),
        "reference_note": reference.describe(),
        "regions": session.regions.json(),
        "series": series,
    });
    write_text(
        &dir.join("convergence.json"),
        &(serde_json::to_string_pretty(&document)? + "\n"),
    )?;
    print!("{}", curves_csv(&curves));
    let show = |s: Option<f64>| s.map_or_else(|| "-".to_owned(), |s| format!("{s:+.3}"));
    for c in &curves {
        let expected = if c.sobol {
            "−0.5; Sobol on an edge −0.75"
        } else {
            "−0.5"
        };
        eprintln!(
            "mcrender: {}: fitted slopes: RMSE {} (ideal {expected}), relMSE {} (ideal twice that)",
            c.name,
            show(c.slope(Measure::Rmse)),
            show(c.slope(Measure::RelMse)),
        );
    }
    eprintln!("mcrender: wrote {}", dir.display());
    Ok(ExitCode::SUCCESS)
}
