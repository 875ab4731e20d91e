//! The one mapping from the engine's [`Error`] to the Python exception hierarchy:
//!
//! ```text
//! UavInfoError(Exception)
//! ├── ParameterError(UavInfoError, ValueError)   bad argument / impossible reading
//! ├── ScenarioError(UavInfoError, ValueError)    malformed scenario file or override
//! ├── ActionError(UavInfoError, ValueError)      malformed action for an agent
//! ├── StateError(UavInfoError, RuntimeError)     call out of order (e.g. step after the end)
//! └── SnapshotError(UavInfoError, ValueError)    snapshot bytes of another format version,
//!                                                truncated, corrupted or not fitting the object
//! ```
//!
//! The leaf classes also derive from the builtin a Python user would try first, so
//! `except ValueError` keeps working.
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use rust_core::Error;

static BASE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static PARAMETER: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static SCENARIO: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static ACTION: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static STATE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static SNAPSHOT: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn make_class(
    py: Python<'_>,
    name: &str,
    doc: &str,
    bases: Bound<'_, PyTuple>,
) -> PyResult<Py<PyType>> {
    let namespace = PyDict::new(py);
    namespace.set_item("__doc__", doc)?;
    namespace.set_item("__module__", "uav_info_env")?;
    let class = py
        .get_type::<PyType>()
        .call1((name, bases, namespace))?
        .cast_into::<PyType>()?;
    Ok(class.unbind())
}

fn class<'py>(py: Python<'py>, cell: &PyOnceLock<Py<PyType>>) -> Bound<'py, PyType> {
    cell.get(py)
        .expect("exception classes are created when the module is imported")
        .bind(py)
        .clone()
}

/// Creates the exception classes and adds them to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let base = make_class(
        py,
        "UavInfoError",
        "Base class of every error raised by uav_info_env.",
        PyTuple::new(py, [py.get_type::<PyException>()])?,
    )?;
    let leaf = |name: &str, doc: &str, builtin: Bound<'_, PyType>| {
        make_class(
            py,
            name,
            doc,
            PyTuple::new(py, [base.bind(py).clone(), builtin])?,
        )
    };
    let parameter = leaf(
        "ParameterError",
        "An argument is outside its domain (the message names it).",
        py.get_type::<PyValueError>(),
    )?;
    let scenario = leaf(
        "ScenarioError",
        "A scenario file or override is malformed (the message gives the field path).",
        py.get_type::<PyValueError>(),
    )?;
    let action = leaf(
        "ActionError",
        "An action is malformed (the message names the agent).",
        py.get_type::<PyValueError>(),
    )?;
    let state = leaf(
        "StateError",
        "A call does not fit the environment's state (e.g. stepping a finished episode).",
        py.get_type::<PyRuntimeError>(),
    )?;
    let snapshot = leaf(
        "SnapshotError",
        "Snapshot or pickle bytes that cannot be restored: another format version, truncated, \
         corrupted, or not fitting the object (the message says which).",
        py.get_type::<PyValueError>(),
    )?;
    for (cell, class) in [
        (&BASE, base),
        (&SNAPSHOT, snapshot),
        (&PARAMETER, parameter),
        (&SCENARIO, scenario),
        (&ACTION, action),
        (&STATE, state),
    ] {
        let bound = class.bind(py).clone();
        m.add(bound.name()?, &bound)?;
        // A re-import of the module in the same interpreter keeps the first classes.
        let _ = cell.set(py, class);
    }
    Ok(())
}

/// Converts an engine error into the matching Python exception.
pub fn to_py_err(err: Error) -> PyErr {
    if err == Error::Interrupted {
        // The engine stopped for a Ctrl-C whose KeyboardInterrupt was consumed by the check
        // (callers normally re-raise the handler's own exception instead).
        return pyo3::exceptions::PyKeyboardInterrupt::new_err("");
    }
    Python::attach(|py| {
        let cell = match &err {
            Error::Interrupted => unreachable!("handled above"),
            Error::InvalidParameter { .. } | Error::ImpossibleReading { .. } => &PARAMETER,
            Error::Scenario { .. } => &SCENARIO,
            Error::InvalidAction { .. } => &ACTION,
            Error::InvalidState(_) => &STATE,
            Error::Snapshot(_) => &SNAPSHOT,
        };
        PyErr::from_type(class(py, cell), err.to_string())
    })
}

/// `Result` extension: `.py_err()?` turns an engine result into a `PyResult`.
pub trait IntoPyResult<T> {
    fn py_err(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for rust_core::Result<T> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(to_py_err)
    }
}

/// A `ParameterError` raised from the bindings themselves (argument conversion problems).
pub fn parameter_error(field: &str, message: impl std::fmt::Display) -> PyErr {
    to_py_err(Error::param(field, message.to_string()))
}
