//! `uav_info_env._core`: thin pyo3 bindings over `rust_core`, one file per concept.
//! Argument conversion and error mapping live here; all math is in the engine.
use pyo3::prelude::*;

mod actions;
mod agent_step;
mod baselines;
mod belief;
mod errors;
mod events;
mod names;
mod observation;
mod pickling;
mod policy;
mod quadrotor;
mod rng;
mod scenario;
mod sensor_model;
mod serde_dict;
mod signals;
mod vector;
mod world;
mod world_knowledge;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    // Loads numpy's C API now: loaded lazily instead, a KeyboardInterrupt pending at its first
    // use would make rust-numpy panic.
    numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add_class::<sensor_model::PySensorModel>()?;
    m.add_class::<belief::PyBelief>()?;
    m.add_class::<quadrotor::PyQuadrotor>()?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<world::PyWorld>()?;
    m.add_class::<policy::PyApfTeam>()?;
    m.add_class::<vector::PyBatchWorld>()?;
    m.add_class::<baselines::PyGridBaselineTeam>()?;
    m.add_class::<baselines::PyBatchTeams>()?;
    m.add_function(wrap_pyfunction!(actions::as_actions, m)?)?;
    m.add_function(wrap_pyfunction!(baselines::apf_seed_py, m)?)?;
    m.add_function(wrap_pyfunction!(vector::episode_seed_py, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::generate_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::builtin_names, m)?)?;
    m.add_function(wrap_pyfunction!(observation::observation_layout, m)?)?;
    m.add_function(wrap_pyfunction!(policy::greedy_actions_py, m)?)?;
    m.add_function(wrap_pyfunction!(observation::state_layout_py, m)?)?;
    observation::register(m)?;
    names::register(m)?;
    m.add("DEFAULT_PHYSICS_DT", rust_core::flight::DEFAULT_PHYSICS_DT)?;
    m.add(
        "OUT_OF_RANGE_READING",
        rust_core::info::OUT_OF_RANGE_READING,
    )?;
    m.add("MAX_CLASSES", rust_core::info::MAX_CLASSES)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
