//! The engine's names and presets as Python reads them: command kinds, action heads, dynamics
//! modes (each spelled as the scenario files spell it) and the APF planner's named settings.
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rust_core::flight::{ActionHead, CommandKind, DynamicsMode};
use rust_core::planner::PlannerParams;
use serde::Serialize;

use crate::serde_dict::to_py_dict;

/// The names of `variants` as serde spells them (the scenario files' spelling).
fn names<'py, T: Serialize>(py: Python<'py>, variants: &[T]) -> PyResult<Bound<'py, PyTuple>> {
    let names = variants
        .iter()
        .map(|v| to_py_dict(py, v))
        .collect::<PyResult<Vec<_>>>()?;
    PyTuple::new(py, names)
}

/// The planner's named settings as full `[planner]` tables: `apf_paper`
/// (`PlannerParams::paper`) and `apf_plus` (`PlannerParams::plus`).
#[pyfunction]
pub fn planner_presets(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let presets = PyDict::new(py);
    presets.set_item("apf_paper", to_py_dict(py, &PlannerParams::paper())?)?;
    presets.set_item("apf_plus", to_py_dict(py, &PlannerParams::plus())?)?;
    Ok(presets)
}

/// Adds `COMMAND_KINDS`, `ACTION_HEADS` and `DYNAMICS_MODES` (tuples of names) to `m`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("COMMAND_KINDS", names(py, &CommandKind::ALL)?)?;
    m.add(
        "ACTION_HEADS",
        names(py, &[ActionHead::Command, ActionHead::TrackedVelocity])?,
    )?;
    m.add(
        "DYNAMICS_MODES",
        names(py, &[DynamicsMode::Full, DynamicsMode::Kinematic])?,
    )?;
    m.add_function(wrap_pyfunction!(planner_presets, m)?)?;
    Ok(())
}
