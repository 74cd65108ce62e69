//! `mcrender diff A B`: the error of image A against reference B — RMSE,
//! relMSE and MAE per channel and overall — and optionally the per-pixel
//! relMSE heat map.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;
use render::image_io::{Image, read_image};
use render::metrics::{self, MetricsError};

use super::colormap::LogScale;
use super::heatmap::heatmap;
use super::picture::preview_scale;
use crate::output::{check_directory_exists, check_distinct};

/// Options of `mcrender diff`.
#[derive(Args, Debug)]
pub struct DiffArgs {
    /// The image to measure (.exr, .pfm, .hdr, .png).
    a: PathBuf,
    /// The reference it is measured against (relMSE divides by its values).
    b: PathBuf,
    /// Also write the per-pixel relMSE heat map (log scale) to this PNG.
    #[arg(long, value_name = "OUT.png")]
    heatmap: Option<PathBuf>,
}

/// Fails unless the heat map's path ends in `.png` and its directory exists.
fn check_heatmap_path(path: &Path) -> Result<()> {
    if !path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        bail!(
            "{}: --heatmap writes a PNG: use a .png name",
            path.display()
        );
    }
    check_directory_exists(path)?;
    Ok(())
}

/// The metrics of `a` against `b`, errors naming both files (`a_path`,
/// `b_path`) as `mcrender diff` words them.
pub fn compare(
    a: &Image,
    a_path: &Path,
    b: &Image,
    b_path: &Path,
) -> Result<metrics::ErrorMetrics> {
    metrics::compare(a, b).map_err(|e| describe(e, a_path, b_path))
}

fn describe(error: MetricsError, a: &Path, b: &Path) -> anyhow::Error {
    match error {
        MetricsError::SizeMismatch { image, reference } => anyhow::anyhow!(
            "{}: image is {}×{} but {} is {}×{}: sizes must match",
            a.display(),
            image.0,
            image.1,
            b.display(),
            reference.0,
            reference.1
        ),
        MetricsError::NotFinite { which, x, y, value } => {
            let path = if which == "image" { a } else { b };
            anyhow::anyhow!(
                "{}: pixel ({x}, {y}) is not finite: {value}",
                path.display()
            )
        }
        MetricsError::Empty => anyhow::anyhow!("{}: the image has no pixels", a.display()),
    }
}

/// Run `mcrender diff`.
pub fn run(args: &DiffArgs) -> Result<ExitCode> {
    if let Some(path) = &args.heatmap {
        check_heatmap_path(path)?;
        check_distinct(&[("--heatmap", path)], &[args.a.clone(), args.b.clone()])?;
    }
    let a = read_image(&args.a)?;
    let b = read_image(&args.b)?;
    let m = compare(&a, &args.a, &b, &args.b)?;
    println!(
        "{} against {} ({}×{})",
        args.a.display(),
        args.b.display(),
        a.width(),
        a.height()
    );
    print!("{m}");
    if let Some(path) = &args.heatmap {
        let values = metrics::rel_mse_map(&a, &b).map_err(|e| describe(e, &args.a, &args.b))?;
        let scale = LogScale::spanning(values.iter().copied());
        let title = format!(
            "relMSE per pixel: {}",
            args.a
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        );
        let picture = heatmap(
            &values,
            a.width(),
            a.height(),
            preview_scale(a.width(), a.height()),
            &scale,
            &title,
        )?;
        picture.write_png(path)?;
        eprintln!("mcrender: wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
