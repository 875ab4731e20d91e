//! The reference policies: `ApfTeam` (the paper's APF planner for every UAV of a world) and the
//! greedy baseline. Each call plans every UAV of the world in one crossing, GIL released.
use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rust_core::policies::{greedy_actions, ApfTeam, TeamPolicy};

use crate::errors::{parameter_error, IntoPyResult};
use crate::world::PyWorld;

pub(crate) fn actions_array<'py>(
    py: Python<'py>,
    actions: Vec<[f64; 4]>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let r = actions.len();
    let flat: Vec<f32> = actions.iter().flatten().map(|&v| v as f32).collect();
    flat.into_pyarray(py).reshape([r, 4])
}

/// The APF planners of every UAV of one world (paper Sec. IV).
#[pyclass(name = "ApfTeam", module = "uav_info_env._core")]
pub struct PyApfTeam {
    pub(crate) inner: ApfTeam,
}

#[pymethods]
impl PyApfTeam {
    /// `ApfTeam(num_uavs, seed=0)`: the seed drives the escape roadmaps' sampling.
    #[new]
    #[pyo3(signature = (num_uavs, seed = 0))]
    fn new(num_uavs: usize, seed: u64) -> PyResult<Self> {
        rust_core::scenario::check_team_size("num_uavs", num_uavs).py_err()?;
        Ok(PyApfTeam {
            inner: ApfTeam::new(num_uavs, seed),
        })
    }

    /// Every planner back to gradient navigation, sampler reseeded.
    #[pyo3(signature = (seed = 0))]
    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }

    /// One decision for every UAV: (num_uavs, 4) float32 env actions (zeros for disabled UAVs).
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        world: PyRef<'py, PyWorld>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let world = &world.inner;
        let team = &mut self.inner;
        let mut actions = vec![[0.0; 4]; world.num_uavs()];
        py.detach(|| team.act(world, &mut actions)).py_err()?;
        actions_array(py, actions)
    }

    /// Each UAV's mode: "gradient_navigation", "measuring" or "minimum_escaping".
    fn modes(&self) -> Vec<&'static str> {
        self.inner.modes().into_iter().map(|m| m.as_str()).collect()
    }

    /// How many local minima UAV `uav`'s planner has detected this episode.
    fn local_minima_detected(&self, uav: usize) -> PyResult<usize> {
        self.inner
            .planner(uav)
            .map(|p| p.local_minima_detected())
            .ok_or_else(|| parameter_error("uav", format!("no UAV {uav}")))
    }

    /// UAV `uav`'s last escape roadmap as a dict of numpy arrays (subspace (2, 3), milestones
    /// (n, 4), potentials (n,), edges (m, 2), path (k, 4)), or None.
    fn roadmap<'py>(&self, py: Python<'py>, uav: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(map) = self.inner.roadmap(uav) else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        let (lo, hi) = map.subspace;
        let corners = vec![lo.x, lo.y, lo.z, hi.x, hi.y, hi.z];
        d.set_item("subspace", corners.into_pyarray(py).reshape([2, 3])?)?;
        let rows = |v: &[[f64; 4]]| -> PyResult<Bound<'py, PyArray2<f64>>> {
            let n = v.len();
            v.iter()
                .flatten()
                .copied()
                .collect::<Vec<_>>()
                .into_pyarray(py)
                .reshape([n, 4])
        };
        d.set_item("milestones", rows(&map.milestones)?)?;
        d.set_item("potentials", map.potentials.clone().into_pyarray(py))?;
        let m = map.edges.len();
        let edges: Vec<u64> = map
            .edges
            .iter()
            .flat_map(|&(a, b)| [a as u64, b as u64])
            .collect();
        d.set_item("edges", edges.into_pyarray(py).reshape([m, 2])?)?;
        d.set_item("path", rows(&map.path)?)?;
        Ok(Some(d))
    }
}

/// The greedy baseline's (num_uavs, 4) float32 env actions for `world`.
#[pyfunction]
#[pyo3(name = "greedy_actions")]
pub fn greedy_actions_py<'py>(
    py: Python<'py>,
    world: PyRef<'py, PyWorld>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let world = &world.inner;
    let mut actions = vec![[0.0; 4]; world.num_uavs()];
    py.detach(|| greedy_actions(world, &mut actions)).py_err()?;
    actions_array(py, actions)
}
