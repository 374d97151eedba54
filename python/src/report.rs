//! Reports as Python dicts (the same keys and values as the CLI's `--json`), and errors as exceptions
//! with the CLI's one-line messages.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What the CLI exits 2 for (bad input): a `ValueError`.
pub(crate) fn bad_input(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// What the CLI exits 1 for (an internal failure, e.g. no GPU adapter): a `RuntimeError`.
pub(crate) fn internal(message: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(message.to_string())
}

/// A serialisable report as a dict: its JSON text, as the CLI's `--json` prints it, read by Python's
/// `json.loads`, so that every value is the one a caller parsing the CLI's output gets (f32 fields are
/// written as their shortest decimal, not as the f32's exact value widened to f64).
pub(crate) fn to_dict<'py>(py: Python<'py>, report: &impl serde::Serialize) -> PyResult<Bound<'py, PyDict>> {
    let text = serde_json::to_string(report).map_err(internal)?;
    py.import("json")?
        .call_method1("loads", (text,))?
        .cast_into::<PyDict>()
        .map_err(|_| internal("a report is not a JSON object"))
}
