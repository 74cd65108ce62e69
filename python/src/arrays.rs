//! Images and point sets between Rust and numpy: a film or an image becomes
//! one float32 `H × W × 3` array (the buffer moved into numpy, not copied);
//! an array of any float dtype becomes an [`Image`] or a list of points,
//! its shape checked first.

use glam::{DVec3, Vec3};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use render::film::{Film, PixelStats};
use render::image_io::Image;

use crate::errors::error;

/// `value` of every pixel of `film` as an `H × W × 3` float32 array, in the
/// f32 values the command line writes to its EXR.
pub fn film_array<'py>(
    py: Python<'py>,
    film: &Film,
    value: impl Fn(&PixelStats) -> DVec3,
) -> PyResult<Bound<'py, PyAny>> {
    let rgb: Vec<f32> = film
        .state()
        .pixels
        .iter()
        .flat_map(|p| value(p).as_vec3().to_array())
        .collect();
    rgb_array(py, rgb, film.width(), film.height())
}

/// `image` as an `H × W × 3` float32 array.
pub fn image_array<'py>(py: Python<'py>, image: &Image) -> PyResult<Bound<'py, PyAny>> {
    let rgb = image.pixels().iter().flat_map(|p| p.to_array()).collect();
    rgb_array(py, rgb, image.width(), image.height())
}

/// Row-major RGB triples as an `H × W × 3` array: the vector becomes the
/// array's buffer, and the reshape is a view of it.
fn rgb_array(py: Python<'_>, rgb: Vec<f32>, width: u32, height: u32) -> PyResult<Bound<'_, PyAny>> {
    let flat = PyArray1::from_vec(py, rgb);
    Ok(flat
        .reshape([height as usize, width as usize, 3])?
        .into_any())
}

/// An `H × W × 3` array (any float dtype) as an image; `what` names it in errors.
pub fn array_image(array: &Bound<'_, PyAny>, what: &str) -> PyResult<Image> {
    let array: PyReadonlyArray3<'_, f32> = float_array(array, what)?;
    let shape = array.shape();
    if shape[2] != 3 || shape[0] == 0 || shape[1] == 0 {
        return Err(error(format!(
            "{what}: expected an H × W × 3 array of RGB pixels, got shape {shape:?}"
        )));
    }
    let (height, width) = (shape[0], shape[1]);
    if u32::try_from(height).is_err() || u32::try_from(width).is_err() {
        return Err(error(format!("{what}: {width}×{height} is too large")));
    }
    let view = array.as_array();
    Ok(Image::from_fn(width as u32, height as u32, |x, y| {
        let (x, y) = (x as usize, y as usize);
        Vec3::new(view[[y, x, 0]], view[[y, x, 1]], view[[y, x, 2]])
    }))
}

/// `array` as a float32 array of its own dimension, converted from any
/// numeric dtype (numpy's `asarray(array, float32)`).
pub fn float_array<'py, D: numpy::ndarray::Dimension>(
    array: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<numpy::PyReadonlyArray<'py, f32, D>> {
    let py = array.py();
    let numpy = py.import("numpy")?;
    let converted = numpy.call_method1("asarray", (array, numpy.getattr("float32")?))?;
    let ndim: usize = converted.getattr("ndim")?.extract()?;
    let expected = D::NDIM.unwrap_or(ndim);
    if ndim != expected {
        let shape: Vec<usize> = converted.getattr("shape")?.extract()?;
        return Err(error(format!(
            "{what}: expected a {expected}-dimensional array, got shape {shape:?}"
        )));
    }
    Ok(converted
        .cast_into::<numpy::PyArray<f32, D>>()
        .map_err(PyErr::from)?
        .readonly())
}

/// The rows of an `n × width` float array, `what` naming it in errors.
pub fn rows<const N: usize>(array: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f32; N]>> {
    let array: PyReadonlyArray2<'_, f32> = float_array(array, what)?;
    let shape = array.shape();
    if shape[1] != N {
        return Err(error(format!(
            "{what}: expected an (n, {N}) array, got shape {shape:?}"
        )));
    }
    Ok(array
        .as_array()
        .rows()
        .into_iter()
        .map(|row| std::array::from_fn(|k| row[k]))
        .collect())
}
