//! Rust errors to Python exceptions: bad input is a `ValueError` naming the argument.

use pyo3::exceptions::PyValueError;
use pyo3::PyResult;

/// Map a core `Result` into a `PyResult` (a local trait: the orphan rule forbids
/// `impl From<ilqr::Error> for PyErr` here).
pub trait PyResultExt<T> {
    fn py(self) -> PyResult<T>;
}

impl<T> PyResultExt<T> for Result<T, ilqr::Error> {
    fn py(self) -> PyResult<T> {
        self.map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

pub fn value_error<T>(msg: impl Into<String>) -> PyResult<T> {
    Err(PyValueError::new_err(msg.into()))
}
