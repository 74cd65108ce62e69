//! Errors across the boundary: every failure of mcrender is a
//! `mcrender.Error` whose message is the command line's one line (what
//! `mcrender` prints after `mcrender: error: `), scenes' errors naming the
//! file and line.

use pyo3::PyErr;
use pyo3::exceptions::PyException;

pyo3::create_exception!(
    mcrender,
    Error,
    PyException,
    "A failure of mcrender — a bad scene, option, image or argument — with the command line's one-line message."
);

/// The error as a `mcrender.Error` with the command line's message.
pub fn to_py(error: anyhow::Error) -> PyErr {
    Error::new_err(mcrender_cli::one_line(&error))
}

/// A `mcrender.Error` with `message`.
pub fn error(message: impl Into<String>) -> PyErr {
    Error::new_err(message.into())
}

/// `Result<T, anyhow::Error>` as a Python result.
pub trait IntoPy<T> {
    /// The value, or the error as a `mcrender.Error`.
    fn py(self) -> Result<T, PyErr>;
}

impl<T, E: Into<anyhow::Error>> IntoPy<T> for Result<T, E> {
    fn py(self) -> Result<T, PyErr> {
        self.map_err(|e| to_py(e.into()))
    }
}
