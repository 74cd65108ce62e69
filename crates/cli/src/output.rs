//! Checks of output paths, made before any work so that a bad path fails in
//! a second, not after the render — among them that no output overwrites an
//! input or another output — and the images a film is written as.

use std::fs::Metadata;
use std::io;
use std::path::{Path, PathBuf};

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

/// Fails when two of `outputs` (each named by its flag) are one file, or
/// an output is one of `inputs`: writing it would destroy the other's data.
/// Paths are compared as the files they resolve to — through symbolic
/// links, `..` and hard links; an output that does not exist yet, as the
/// file it would create.
pub fn check_distinct(outputs: &[(&str, &Path)], inputs: &[PathBuf]) -> Result<()> {
    let resolve = |path: &Path| {
        FileKey::of(path).with_context(|| format!("{}: cannot resolve the path", path.display()))
    };
    let input_keys: Vec<FileKey> = inputs.iter().map(|p| resolve(p)).collect::<Result<_>>()?;
    let mut seen: Vec<(FileKey, &str, &Path)> = Vec::with_capacity(outputs.len());
    for &(flag, path) in outputs {
        let key = resolve(path)?;
        if let Some((_, other, other_path)) = seen.iter().find(|(k, ..)| *k == key) {
            bail!(
                "{flag} {}: the same file as {other} {}; each output needs a file of its own",
                path.display(),
                other_path.display()
            );
        }
        if let Some(i) = input_keys.iter().position(|k| *k == key) {
            bail!(
                "{flag} {}: the same file as the input {}, which it would overwrite",
                path.display(),
                inputs[i].display()
            );
        }
        seen.push((key, flag, path));
    }
    Ok(())
}

/// The file a path names, for [`check_distinct`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FileKey {
    /// An existing file: its device and inode.
    Existing(u64, u64),
    /// A file not yet created: where it would be, with its directory resolved.
    New(PathBuf),
}

impl FileKey {
    /// The file `path` names: the existing file it leads to, or where a
    /// write would create it (following a dangling symbolic link).
    pub fn of(path: &Path) -> io::Result<Self> {
        match std::fs::metadata(path) {
            Ok(metadata) => Ok(Self::of_metadata(&metadata)),
            Err(error) if error.kind() == io::ErrorKind::NotFound => {
                new_file(path, 40).map(Self::New)
            }
            Err(error) => Err(error),
        }
    }

    /// The existing file whose metadata is `metadata`.
    pub fn of_metadata(metadata: &Metadata) -> Self {
        use std::os::unix::fs::MetadataExt;
        Self::Existing(metadata.dev(), metadata.ino())
    }
}

/// Where writing to `path`, which does not exist, creates a file: its
/// directory resolved, or for a dangling symbolic link its target's (up to
/// `hops` links deep, as the system follows them).
fn new_file(path: &Path, hops: u32) -> io::Result<PathBuf> {
    let directory = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if let Ok(target) = std::fs::read_link(path) {
        if hops == 0 {
            return Err(io::Error::other("too many levels of symbolic links"));
        }
        return new_file(&directory.join(target), hops - 1);
    }
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::other("the path names no file"))?;
    Ok(std::fs::canonicalize(directory)?.join(name))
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
