//! Python keywords as command-line tokens: `light_samples=4` is
//! `--light-samples=4` (one token, so that a negative value is not taken for
//! a flag), `nee=True` is `--nee=on`, `None` leaves an option out. The tokens are then parsed by the command line's own parser
//! (`mcrender_cli::render_options::RenderOptions::parse_tokens`), so a
//! keyword means what its flag means and fails with the flag's message.

use mcrender_cli::render_options::RenderOptions;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

use crate::errors::IntoPy;

/// The tokens of `options` (keyword → value), in their order.
pub fn tokens(options: &Bound<'_, PyDict>) -> PyResult<Vec<String>> {
    let mut tokens = Vec::new();
    for (key, value) in options.iter() {
        if value.is_none() {
            continue;
        }
        let key: String = key.extract()?;
        let value: String = if value.is_instance_of::<PyBool>() {
            if value.is_truthy()? { "on" } else { "off" }.to_owned()
        } else if value.is_instance_of::<PyString>() {
            value.extract()?
        } else {
            value.str()?.extract()?
        };
        tokens.push(format!("--{}={value}", key.replace('_', "-")));
    }
    Ok(tokens)
}

/// The render options of the keywords `options`.
pub fn parse(options: &Bound<'_, PyDict>) -> PyResult<RenderOptions> {
    let tokens = tokens(options)?;
    let tokens: Vec<&str> = tokens.iter().map(String::as_str).collect();
    RenderOptions::parse_tokens(&tokens).py()
}
