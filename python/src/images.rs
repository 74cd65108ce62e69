//! Image files and error metrics: `read_image`, `write_image` with the
//! command line's readers and writers, and `diff` — `mcrender diff`'s RMSE,
//! relMSE and MAE (`render::metrics`) of an image against a reference, each
//! a file, an array or a render.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use render::image_io::{self, Image, WriteOptions};
use render::metrics::PerChannel;

use crate::arrays::{array_image, image_array};
use crate::errors::{IntoPy, error};
use crate::render::RenderResult;

/// The image file at `path` (.exr, .pfm, .hdr, .png) as an `H × W × 3`
/// float32 array of linear RGB.
#[pyfunction]
pub fn read_image(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let image = image_io::read_image(&path).py()?;
    image_array(py, &image)
}

/// Writes the `H × W × 3` array to `path`, its format by extension; PNG is
/// sRGB-encoded after `exposure` stops.
#[pyfunction]
#[pyo3(signature = (path, image, exposure = 0.0))]
pub fn write_image(path: PathBuf, image: &Bound<'_, PyAny>, exposure: f32) -> PyResult<()> {
    if !exposure.is_finite() {
        return Err(error(format!(
            "--exposure must be a finite number of stops, got {exposure}"
        )));
    }
    mcrender_cli::output::check_output(&path, true).py()?;
    let image = array_image(image, "image")?;
    image_io::write_image(
        &path,
        &image,
        &WriteOptions {
            exposure_stops: exposure,
            ..WriteOptions::default()
        },
    )
    .py()
}

/// An image argument: a file (read), a render (its mean) or an array; and
/// the name its errors use — the file's path, else `what`.
pub fn image_argument(value: &Bound<'_, PyAny>, what: &str) -> PyResult<(Image, PathBuf)> {
    if value.is_instance_of::<PyString>() || value.hasattr("__fspath__")? {
        let path: PathBuf = value.extract()?;
        let image = image_io::read_image(&path).py()?;
        return Ok((image, path));
    }
    let array = match value.cast::<RenderResult>() {
        Ok(result) => result.get().image(value.py()).into_bound(value.py()),
        Err(_) => value.clone(),
    };
    Ok((array_image(&array, what)?, PathBuf::from(what)))
}

/// The error of `a` against the reference `b` (files, arrays or renders):
/// the numbers `mcrender diff` prints, as a dict of `rmse`, `relmse`, `mae`
/// (over all pixels and channels) and `rmse_rgb`, `relmse_rgb`, `mae_rgb`
/// (per channel).
#[pyfunction]
pub fn diff<'py>(a: &Bound<'py, PyAny>, b: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let (image, a_name) = image_argument(a, "a")?;
    let (reference, b_name) = image_argument(b, "b")?;
    let metrics = mcrender_cli::lab::diff::compare(&image, &a_name, &reference, &b_name).py()?;
    let dict = PyDict::new(a.py());
    let entries: [(&str, PerChannel); 3] = [
        ("rmse", metrics.rmse),
        ("relmse", metrics.rel_mse),
        ("mae", metrics.mae),
    ];
    for (name, value) in entries {
        dict.set_item(name, value.overall)?;
        dict.set_item(format!("{name}_rgb"), value.channels)?;
    }
    Ok(dict)
}
