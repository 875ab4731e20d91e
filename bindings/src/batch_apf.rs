//! `uav_info_env._core.BatchApf`: the APF planner for every UAV of every world of a
//! `BatchWorld` in one call (rust_core's `BatchApf`), the worlds planned in parallel on the
//! batch's pool with the GIL released.
use numpy::{IntoPyArray, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use rust_core::batch::{apf_seed, BatchApf};

use crate::errors::{parameter_error, IntoPyResult};
use crate::vector::PyBatchWorld;

/// One APF team per world of `batch`, reset whenever its world starts an episode (seeded
/// `apf_seed(episode_seed(seed, k), i)` for world i's episode k).
#[pyclass(name = "BatchApf", module = "uav_info_env._core")]
pub struct PyBatchApf {
    pub(crate) inner: BatchApf,
    /// The actions of the current call, reused across calls.
    actions: Vec<[f64; 4]>,
}

impl PyBatchApf {
    pub(crate) fn from_planners(inner: BatchApf) -> Self {
        PyBatchApf {
            inner,
            actions: Vec::new(),
        }
    }
}

#[pymethods]
impl PyBatchApf {
    #[new]
    fn new(batch: PyRef<'_, PyBatchWorld>) -> Self {
        let inner = BatchApf::new(&batch.inner);
        let size = batch.inner.num_worlds() * batch.inner.num_agents();
        PyBatchApf {
            inner,
            actions: vec![[0.0; 4]; size],
        }
    }

    /// One decision for every UAV of every world of `batch` (the batch these planners were
    /// built for): (N, agents, 4) float64 env actions, zeros for disabled UAVs.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        batch: PyRef<'py, PyBatchWorld>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let world = &batch.inner;
        let (n, r) = (world.num_worlds(), world.num_agents());
        self.actions.resize(n * r, [0.0; 4]);
        let (apf, actions) = (&mut self.inner, &mut self.actions);
        py.detach(|| apf.act(world, actions)).py_err()?;
        let flat: Vec<f64> = self.actions.iter().flatten().copied().collect();
        flat.into_pyarray(py).reshape([n, r, 4])
    }

    /// Each UAV's planner mode in world `index`.
    fn modes(&self, index: usize) -> PyResult<Vec<&'static str>> {
        let team = self.inner.team(index).ok_or_else(|| {
            parameter_error(
                "index",
                format!("world {index} is outside 0..{}", self.inner.num_worlds()),
            )
        })?;
        Ok(team.modes().into_iter().map(|m| m.as_str()).collect())
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_worlds()
    }
    /// Deprecated alias of `num_envs`.
    #[getter]
    fn num_worlds(&self, py: Python<'_>) -> PyResult<usize> {
        crate::vector::warn_num_worlds(py)?;
        Ok(self.inner.num_worlds())
    }
}

/// The seed of the APF planners of world `index` in an episode with world seed `world_seed`
/// (world 0 keeps `world_seed`, as `APFPolicy.reset(seed)` after `env.reset(seed)`).
#[pyfunction]
#[pyo3(name = "apf_seed")]
pub fn apf_seed_py(world_seed: u64, index: usize) -> u64 {
    apf_seed(world_seed, index)
}
