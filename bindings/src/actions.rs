//! The one input policy for actions and commands, shared by `World.step`, `BatchWorld.step`,
//! `Quadrotor.step` and (through `as_actions`) the Python front ends: anything numpy reads as a
//! real-number array (float, signed or unsigned int; any memory layout, C, Fortran or strided)
//! of the expected shape is accepted and read as float64; `None`, bool, complex, object, string
//! and other dtypes, ragged lists and wrong shapes are an `ActionError` naming the argument.
//! Finiteness is checked by the engine, per agent (a disabled agent's NaN is ignored).
use numpy::{PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rust_core::Error;

use crate::errors::to_py_err;

fn action_error(name: &str, message: impl Into<String>) -> PyErr {
    to_py_err(Error::InvalidAction {
        agent: name.to_string(),
        message: message.into(),
    })
}

/// A shape as numpy prints it: `(2, 4)`, `(4,)`.
fn tuple(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Reads `value` as a float64 array of shape `shape` (row-major order of its logical indices),
/// under the policy of the module doc; `name` names it in errors.
pub fn read_actions(value: &Bound<'_, PyAny>, shape: &[usize], name: &str) -> PyResult<Vec<f64>> {
    let py = value.py();
    if value.is_none() {
        return Err(action_error(
            name,
            "is None; expected an array of real numbers",
        ));
    }
    let numpy = py.import("numpy")?;
    let array = numpy.call_method1("asarray", (value,)).map_err(|e| {
        // Only a conversion failure (an `Exception`) is the action's fault; KeyboardInterrupt,
        // SystemExit and other `BaseException`s raised meanwhile pass through unchanged.
        if e.is_instance_of::<pyo3::exceptions::PyException>(py) {
            action_error(name, format!("is not an array of numbers ({e})"))
        } else {
            e
        }
    })?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(action_error(
            name,
            format!(
                "dtype must be a real number type (float or int), got {}",
                dtype.str()?
            ),
        ));
    }
    let got: Vec<usize> = array.getattr("shape")?.extract()?;
    if got != shape {
        return Err(action_error(
            name,
            format!("expected shape {}, got {}", tuple(shape), tuple(&got)),
        ));
    }
    let floats = array.call_method1("astype", ("float64",))?;
    let floats: PyReadonlyArrayDyn<'_, f64> = floats.extract()?;
    debug_assert_eq!(floats.shape(), shape);
    Ok(floats.as_array().iter().copied().collect())
}

/// `as_actions(value, shape, name)`: `value` as a float64 array of `shape` under the action
/// policy (see the module doc), or an `ActionError` naming `name`. For the Python front ends.
#[pyfunction]
pub fn as_actions<'py>(
    py: Python<'py>,
    value: &Bound<'py, PyAny>,
    shape: Vec<usize>,
    name: &str,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    use numpy::IntoPyArray;
    let values = read_actions(value, &shape, name)?;
    values.into_pyarray(py).reshape(shape)
}
