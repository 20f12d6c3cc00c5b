//! Rust errors to Python exceptions: bad input is a `ValueError` naming the argument; a bad
//! policy bank file is a `PolicyFileError` (a `ValueError`).

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyResult;

create_exception!(goalassist._core, PolicyFileError, PyValueError, "A policy bank file is corrupt, truncated or of an unknown version.");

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

impl<T> PyResultExt<T> for Result<T, lbc::Error> {
    fn py(self) -> PyResult<T> {
        self.map_err(|e| PyValueError::new_err(e.to_string()))
    }
}

impl<T> PyResultExt<T> for Result<T, lbc::bank_io::BankFileError> {
    fn py(self) -> PyResult<T> {
        self.map_err(|e| PolicyFileError::new_err(e.to_string()))
    }
}

pub fn value_error<T>(msg: impl Into<String>) -> PyResult<T> {
    Err(PyValueError::new_err(msg.into()))
}
