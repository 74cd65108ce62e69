//! `mcrender._mcrender`, the extension module under the Python package
//! `mcrender`: scenes and their renders as numpy arrays (`scene`, `render`,
//! `options`), the lab's comparison (`compare`) and error metrics
//! (`images`), the warps of `sampling::warp` over arrays (`warps`) and the
//! χ² harness of `sampling::gof` on Python functions (`chi2`).
//!
//! Every failure is a `mcrender.Error` carrying the command line's one-line
//! message (`errors`); the Python modules in `python/mcrender/` document
//! the public API and call these functions.

mod arrays;
mod chi2;
mod compare;
mod errors;
mod images;
mod interrupt;
mod options;
mod render;
mod scene;
mod warps;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _mcrender(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<errors::Error>())?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<render::RenderResult>()?;
    m.add_class::<chi2::Chi2Result>()?;
    m.add_function(wrap_pyfunction!(scene::load, m)?)?;
    m.add_function(wrap_pyfunction!(images::read_image, m)?)?;
    m.add_function(wrap_pyfunction!(images::write_image, m)?)?;
    m.add_function(wrap_pyfunction!(images::diff, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(warps::warp_list, m)?)?;
    m.add_function(wrap_pyfunction!(warps::warp_sample, m)?)?;
    m.add_function(wrap_pyfunction!(warps::warp_pdf, m)?)?;
    m.add_function(wrap_pyfunction!(warps::warp_invert, m)?)?;
    m.add_function(wrap_pyfunction!(chi2::chi2, m)?)?;
    Ok(())
}
