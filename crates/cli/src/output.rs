//! Checks of output paths, made before any work so that a bad path fails in
//! a second, not after the render; and the images a film is written as.

use std::path::Path;

use anyhow::{Context, Result, bail};
use render::film::Film;
use render::image_io::{ImageError, ImageFormat, WriteOptions, write_image};

use crate::lab::colormap::LogScale;
use crate::lab::heatmap::heatmap;
use crate::lab::picture::preview_scale;

/// Fails before any work when an output `path` cannot be written: its
/// extension names no image format (when it is an `image`), it is a
/// directory, its directory does not exist, or a file cannot be created there.
pub fn check_output(path: &Path, image: bool) -> Result<()> {
    if image && ImageFormat::from_path(path).is_none() {
        return Err(ImageError::UnknownFormat {
            path: path.to_owned(),
            extension: path
                .extension()
                .map(|e| e.to_string_lossy().into_owned())
                .unwrap_or_default(),
        }
        .into());
    }
    if path.is_dir() {
        bail!("{}: is a directory", path.display());
    }
    let directory = check_directory_exists(path)?;
    // Create (and remove) a file beside it: a read-only directory fails now,
    // not after the render.
    let probe = directory.join(format!(".mcrender-probe-{}", std::process::id()));
    std::fs::File::create_new(&probe)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    // Best effort: the probe is empty and hidden.
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Fails unless the directory `path` would be written in exists; returns it
/// (`.` for a bare file name).
pub fn check_directory_exists(path: &Path) -> Result<&Path> {
    let directory = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !directory.is_dir() {
        bail!(
            "{}: cannot write: directory {} does not exist",
            path.display(),
            directory.display()
        );
    }
    Ok(directory)
}

/// Creates the output directory `dir` (and its parents) unless it exists;
/// fails if it is a file.
pub fn create_output_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("{}: is not a directory", dir.display());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))
}

/// Writes the film's mean to `image` and, if asked, its variance of the mean
/// to `variance`: the values in a linear format, or as a PNG the heat map of
/// the channels' mean on a log scale with its colour bar (the lab's
/// variance maps) — linear sRGB would be near black.
pub fn write_film_images(
    film: &Film,
    image: &Path,
    variance: Option<&Path>,
    options: &WriteOptions,
) -> Result<()> {
    write_image(image, &film.mean_image(), options)?;
    if let Some(path) = variance {
        let variance = film.variance_of_mean_image();
        if ImageFormat::from_path(path) == Some(ImageFormat::Png) {
            let values: Vec<f64> = variance
                .pixels()
                .iter()
                .map(|v| f64::from(v.element_sum()) / 3.0)
                .collect();
            let (width, height) = (variance.width(), variance.height());
            let map = heatmap(
                &values,
                width,
                height,
                preview_scale(width, height),
                &LogScale::spanning(values.iter().copied()),
                "variance of the mean (log scale)",
            )?;
            map.write_png(path)?;
        } else {
            write_image(path, &variance, options)?;
        }
    }
    Ok(())
}
