//! `voltf.VoltfError`: every failure, with the CLI's one-line message.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    voltf,
    VoltfError,
    PyException,
    "A voltf failure: the file and the problem in one line, as the CLI prints it."
);

/// The exception for `error`, its causes joined into one line as the CLI's `error:` line.
pub fn to_py(error: &anyhow::Error) -> PyErr {
    VoltfError::new_err(format!("{error:#}").replace('\n', " "))
}

/// `result` with its error turned into a [`VoltfError`].
pub fn check<T, E: Into<anyhow::Error>>(result: Result<T, E>) -> PyResult<T> {
    result.map_err(|e| to_py(&e.into()))
}
