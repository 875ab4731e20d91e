//! Observation layouts (names, slices, bounds) and in-place observation writers.
use numpy::{PyArray2, PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rust_core::observation::{
    agent_layout, observation_entity_kinds, observation_entity_slots, state_layout,
    write_agent_observations, write_state, ObservationLayout, ObservationScratch,
    OBSERVATION_ENTITIES, OWN_OBSERVATION_WIDTH, STATE_ENTITIES,
};
use rust_core::world::World;

use crate::errors::{parameter_error, IntoPyResult};
use crate::scenario::PyScenario;

fn layout_list<'py>(py: Python<'py>, layout: &ObservationLayout) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for f in layout.fields() {
        list.append((f.name.as_str(), f.offset, f.offset + f.len, f.low, f.high))?;
    }
    Ok(list)
}

/// The agent observation layout of `scenario`: a list of (name, start, stop, low, high).
#[pyfunction]
pub fn observation_layout<'py>(
    py: Python<'py>,
    scenario: PyRef<'_, PyScenario>,
) -> PyResult<Bound<'py, PyList>> {
    layout_list(py, &agent_layout(&scenario.inner))
}

/// The global state layout of `scenario`: a list of (name, start, stop, low, high).
#[pyfunction]
#[pyo3(name = "state_layout")]
pub fn state_layout_py<'py>(
    py: Python<'py>,
    scenario: PyRef<'_, PyScenario>,
) -> PyResult<Bound<'py, PyList>> {
    layout_list(py, &state_layout(&scenario.inner))
}

/// The entity slots of an agent's observation in `scenario`: `(own, [(kind, offset, slots,
/// width), ...])`, `own` values of the agent's own block first, then each kind's `slots` slots of
/// `width` values (its mask last) from `offset`, in layout order.
#[pyfunction]
pub fn observation_entities(
    scenario: PyRef<'_, PyScenario>,
) -> (usize, Vec<(&'static str, usize, usize, usize)>) {
    let mut offset = OWN_OBSERVATION_WIDTH;
    let slots = observation_entity_slots(&scenario.inner);
    let kinds = (observation_entity_kinds(&scenario.inner)
        .into_iter()
        .zip(slots))
    .map(|(kind, slots)| {
        let span = (kind.name, offset, slots, kind.width);
        offset += slots * kind.width;
        span
    })
    .collect();
    (OWN_OBSERVATION_WIDTH, kinds)
}

/// Adds `OBSERVATION_ENTITY_WIDTHS` and `STATE_ENTITY_WIDTHS` (lists of (kind, values per
/// entity), in layout order; an observation slot's mask included) to `m`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let widths = |kinds: &[rust_core::observation::EntityKind]| -> Vec<(&'static str, usize)> {
        kinds.iter().map(|k| (k.name, k.width)).collect()
    };
    m.add("OBSERVATION_ENTITY_WIDTHS", widths(&OBSERVATION_ENTITIES))?;
    m.add("STATE_ENTITY_WIDTHS", widths(&STATE_ENTITIES))?;
    m.add_function(wrap_pyfunction!(observation_entities, m)?)?;
    Ok(())
}

/// Writes every agent's observation into `out` (float32, shape (num_uavs, size), C-contiguous),
/// with the GIL released. `size` is the agent layout's size, computed once by the caller (building
/// the layout formats every field name, which would cost as much as a small world's observation).
pub fn observe_into(
    py: Python<'_>,
    world: &World,
    size: usize,
    scratch: &mut ObservationScratch,
    mut out: PyReadwriteArray2<'_, f32>,
) -> PyResult<()> {
    let r = world.num_uavs();
    if out.shape() != [r, size] {
        return Err(parameter_error(
            "out",
            format!("expected shape ({r}, {size}), got {:?}", out.shape()),
        ));
    }
    let slice = out
        .as_slice_mut()
        .map_err(|_| parameter_error("out", "must be C-contiguous"))?;
    py.detach(|| write_agent_observations(world, scratch, slice))
        .py_err()
}

/// Writes the global state into `out` (float32, shape (size,)); `size` as for [`observe_into`].
pub fn state_into(world: &World, size: usize, mut out: PyReadwriteArray1<'_, f32>) -> PyResult<()> {
    let slice = out
        .as_slice_mut()
        .map_err(|_| parameter_error("out", "must be C-contiguous"))?;
    if slice.len() != size {
        return Err(parameter_error(
            "out",
            format!("expected {size} values, got {}", slice.len()),
        ));
    }
    write_state(world, slice).py_err()
}

/// A fresh (num_uavs, size) float32 buffer for [`observe_into`].
pub fn observation_buffer<'py>(
    py: Python<'py>,
    world: &World,
    size: usize,
) -> Bound<'py, PyArray2<f32>> {
    PyArray2::zeros(py, [world.num_uavs(), size], false)
}
