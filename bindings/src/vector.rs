//! `uav_info_env._core.BatchWorld`: N worlds stepped in one call (rust_core's `BatchWorld`),
//! with the GIL released, into numpy buffers allocated once at construction. Every call returns
//! those same arrays (views overwritten by the next call: copy what you keep).
use crate::actions::read_actions;
use crate::errors::{parameter_error, IntoPyResult};
use crate::scenario::PyScenario;
use crate::signals::Signals;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rust_core::batch::{episode_seed, AutoresetMode, BatchBuffers, BatchWorld};

/// N worlds of one scenario: `reset(seed)`, `step(actions)`; see rust_core's `BatchWorld` for
/// the seeding, auto-reset and masking rules.
#[pyclass(name = "BatchWorld", module = "uav_info_env._core")]
pub struct PyBatchWorld {
    pub(crate) inner: BatchWorld,
    /// The actions of the current call, converted once per step into a reused buffer.
    actions: Vec<[f64; 4]>,
    observations: Py<PyArray3<f32>>,
    final_observations: Py<PyArray3<f32>>,
    rewards: Py<PyArray2<f64>>,
    terminated: Py<PyArray2<bool>>,
    active: Py<PyArray2<bool>>,
    truncated: Py<PyArray1<bool>>,
    episode_over: Py<PyArray1<bool>>,
    reset: Py<PyArray1<bool>>,
    states: Py<PyArray2<f32>>,
}

/// Write access to one of the batch's own buffers: a `ParameterError`, not a panic, when Python
/// has made it read-only or changed its shape in place (`array.shape = ...`).
fn writer<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    array: &Bound<'py, numpy::PyArray<T, D>>,
    name: &str,
    shape: &[usize],
) -> PyResult<numpy::PyReadwriteArray<'py, T, D>> {
    if array.shape() != shape {
        return Err(parameter_error(
            name,
            format!(
                "buffer has shape {:?}, the batch needs {shape:?} (it was reshaped from Python?)",
                array.shape()
            ),
        ));
    }
    array
        .try_readwrite()
        .map_err(|e| parameter_error(name, format!("buffer is not writeable ({e})")))
}

fn slice_error(name: &str) -> PyErr {
    parameter_error(
        name,
        "buffer is not C-contiguous (it was replaced from Python?)",
    )
}

/// Write access to every output buffer of a step (all checked before any is written).
struct Outputs<'py> {
    observations: numpy::PyReadwriteArray<'py, f32, numpy::Ix3>,
    final_observations: numpy::PyReadwriteArray<'py, f32, numpy::Ix3>,
    rewards: numpy::PyReadwriteArray<'py, f64, numpy::Ix2>,
    terminated: numpy::PyReadwriteArray<'py, bool, numpy::Ix2>,
    active: numpy::PyReadwriteArray<'py, bool, numpy::Ix2>,
    truncated: numpy::PyReadwriteArray<'py, bool, numpy::Ix1>,
    episode_over: numpy::PyReadwriteArray<'py, bool, numpy::Ix1>,
    reset: numpy::PyReadwriteArray<'py, bool, numpy::Ix1>,
}

impl Outputs<'_> {
    /// The flags after a reset of every world: every agent active and playing, nothing over.
    fn mark_all_reset(&mut self) {
        self.terminated.as_array_mut().fill(false);
        self.active.as_array_mut().fill(true);
        self.truncated.as_array_mut().fill(false);
        self.episode_over.as_array_mut().fill(false);
        self.reset.as_array_mut().fill(true);
        self.rewards.as_array_mut().fill(0.0);
    }

    fn buffers(&mut self) -> PyResult<BatchBuffers<'_>> {
        Ok(BatchBuffers {
            observations: slice(&mut self.observations, "observations")?,
            final_observations: slice(&mut self.final_observations, "final_observations")?,
            rewards: slice(&mut self.rewards, "rewards")?,
            terminated: slice(&mut self.terminated, "terminated")?,
            active: slice(&mut self.active, "active")?,
            truncated: slice(&mut self.truncated, "truncated")?,
            episode_over: slice(&mut self.episode_over, "episode_over")?,
            reset: slice(&mut self.reset, "reset")?,
        })
    }
}

fn slice<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    array: &'a mut numpy::PyReadwriteArray<'_, T, D>,
    name: &str,
) -> PyResult<&'a mut [T]> {
    array.as_slice_mut().map_err(|_| slice_error(name))
}

impl PyBatchWorld {
    /// Wraps an engine batch with freshly allocated (zeroed) output buffers.
    pub(crate) fn from_batch(py: Python<'_>, inner: BatchWorld) -> Self {
        let mut batch = PyBatchWorld {
            actions: Vec::new(),
            observations: PyArray3::zeros(py, [0, 0, 0], false).unbind(),
            final_observations: PyArray3::zeros(py, [0, 0, 0], false).unbind(),
            rewards: PyArray2::zeros(py, [0, 0], false).unbind(),
            terminated: PyArray2::zeros(py, [0, 0], false).unbind(),
            active: PyArray2::zeros(py, [0, 0], false).unbind(),
            truncated: PyArray1::zeros(py, 0, false).unbind(),
            episode_over: PyArray1::zeros(py, 0, false).unbind(),
            reset: PyArray1::zeros(py, 0, false).unbind(),
            states: PyArray2::zeros(py, [0, 0], false).unbind(),
            inner,
        };
        batch.reallocate(py);
        batch
    }

    /// New zeroed output buffers of the shapes the engine batch needs now (after a restore that
    /// switched scenario or number of worlds).
    pub(crate) fn reallocate(&mut self, py: Python<'_>) {
        let [n, r, size, state_size] = self.sizes();
        self.actions = vec![[0.0; 4]; n * r];
        self.observations = PyArray3::zeros(py, [n, r, size], false).unbind();
        self.final_observations = PyArray3::zeros(py, [n, r, size], false).unbind();
        self.rewards = PyArray2::zeros(py, [n, r], false).unbind();
        self.terminated = PyArray2::zeros(py, [n, r], false).unbind();
        self.active = PyArray2::zeros(py, [n, r], false).unbind();
        self.truncated = PyArray1::zeros(py, n, false).unbind();
        self.episode_over = PyArray1::zeros(py, n, false).unbind();
        self.reset = PyArray1::zeros(py, n, false).unbind();
        self.states = PyArray2::zeros(py, [n, state_size], false).unbind();
    }

    /// Converts a step's `(N, r, 4)` actions into the reused action buffer.
    fn read_step_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let (n, r) = (self.inner.num_envs(), self.inner.num_agents());
        let values = read_actions(actions, &[n, r, 4], "actions")?;
        for (slot, row) in self.actions.iter_mut().zip(values.chunks_exact(4)) {
            *slot = [row[0], row[1], row[2], row[3]];
        }
        Ok(())
    }

    /// (worlds, agents, observation size, state size): the buffers' shapes follow from them.
    pub(crate) fn sizes(&self) -> [usize; 4] {
        let b = &self.inner;
        [
            b.num_envs(),
            b.num_agents(),
            b.observation_size(),
            b.state_size(),
        ]
    }

    /// The output buffers (name, array), for pickling.
    pub(crate) fn buffers<'py>(&self, py: Python<'py>) -> [(&'static str, Bound<'py, PyAny>); 9] {
        [
            (
                "observations",
                self.observations.bind(py).clone().into_any(),
            ),
            (
                "final_observations",
                self.final_observations.bind(py).clone().into_any(),
            ),
            ("rewards", self.rewards.bind(py).clone().into_any()),
            ("terminated", self.terminated.bind(py).clone().into_any()),
            ("active", self.active.bind(py).clone().into_any()),
            ("truncated", self.truncated.bind(py).clone().into_any()),
            (
                "episode_over",
                self.episode_over.bind(py).clone().into_any(),
            ),
            ("reset", self.reset.bind(py).clone().into_any()),
            ("states", self.states.bind(py).clone().into_any()),
        ]
    }

    /// Write access to every step output, each checked (shape, writeable) before any is used.
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Outputs<'py>> {
        let [n, r, size, _] = self.sizes();
        Ok(Outputs {
            observations: writer(self.observations.bind(py), "observations", &[n, r, size])?,
            final_observations: writer(
                self.final_observations.bind(py),
                "final_observations",
                &[n, r, size],
            )?,
            rewards: writer(self.rewards.bind(py), "rewards", &[n, r])?,
            terminated: writer(self.terminated.bind(py), "terminated", &[n, r])?,
            active: writer(self.active.bind(py), "active", &[n, r])?,
            truncated: writer(self.truncated.bind(py), "truncated", &[n])?,
            episode_over: writer(self.episode_over.bind(py), "episode_over", &[n])?,
            reset: writer(self.reset.bind(py), "reset", &[n])?,
        })
    }

    /// The flags after a reset of every world (see [`Outputs::mark_all_reset`]).
    fn mark_all_reset(&self, py: Python<'_>) -> PyResult<()> {
        self.outputs(py)?.mark_all_reset();
        Ok(())
    }

    fn per_world<'py, T: numpy::Element>(
        &self,
        py: Python<'py>,
        value: impl Fn(&rust_core::world::World) -> T,
    ) -> PyResult<Bound<'py, PyArray1<T>>> {
        let values = (0..self.inner.num_envs())
            .map(|i| self.inner.world(i).map(&value))
            .collect::<rust_core::Result<Vec<T>>>()
            .py_err()?;
        Ok(values.into_pyarray(py))
    }
}

#[pymethods]
impl PyBatchWorld {
    /// `num_envs` copies of `scenario`, reset with `seed`; `autoreset_mode` is "next_step"
    /// (Gymnasium's default) or "same_step"; `threads` = 0 uses every core. With
    /// `episode_ends_with=j`, UAV j's collision also ends its world's episode (single learner).
    #[new]
    #[pyo3(signature = (scenario, num_envs, seed = 0, autoreset_mode = "next_step", threads = 0, episode_ends_with = None))]
    fn new(
        py: Python<'_>,
        scenario: PyRef<'_, PyScenario>,
        num_envs: usize,
        seed: u64,
        autoreset_mode: &str,
        threads: usize,
        episode_ends_with: Option<usize>,
    ) -> PyResult<Self> {
        let mode: AutoresetMode = autoreset_mode.parse().py_err()?;
        let scenario = scenario.inner.clone();
        let mut inner = py
            .detach(|| BatchWorld::new(scenario, num_envs, seed, mode, threads))
            .py_err()?;
        inner.set_episode_ends_with(episode_ends_with).py_err()?;
        let mut batch = PyBatchWorld::from_batch(py, inner);
        batch.observe(py)?;
        batch.mark_all_reset(py)?;
        Ok(batch)
    }

    /// Starts episode 0 of every world from `seed` (world i: `World.reset(seed, env_index=i)`),
    /// or with `seed=None` every world's next episode; returns the (N, r, size) observations.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        // Every buffer is checked (shape, writeable) before any world or flag changes.
        let mut outputs = self.outputs(py)?;
        let out = slice(&mut outputs.observations, "observations")?;
        let inner = &mut self.inner;
        py.detach(|| match seed {
            Some(seed) => inner.reset(seed, out),
            None => inner.reset_next_episodes(out),
        })
        .py_err()?;
        outputs.mark_all_reset();
        drop(outputs);
        Ok(self.observations.bind(py).clone())
    }

    /// One step of every world. `actions`: (N, r, 4) float32/float64 in [-1, 1] (non-finite
    /// values are an `ActionError` naming the world and agent, unless that agent does not act).
    /// Returns `(observations, rewards, terminated, truncated)`: (N, r, size) float32, (N, r)
    /// float64, (N, r) bool, (N,) bool; `active`, `episode_over`, `reset` and
    /// `final_observations` are properties updated by the same call.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray3<f32>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        self.read_step_actions(actions)?;
        {
            let mut outputs = self.outputs(py)?;
            let out = outputs.buffers()?;
            let inner = &mut self.inner;
            let actions = &self.actions;
            let mut signals = Signals::default();
            let result =
                py.detach(|| inner.step_interruptible(actions, out, &mut || signals.interrupted()));
            signals.result(result)?;
        }
        let observations = self.observations.bind(py).clone();
        let rewards = self.rewards.bind(py).clone();
        let terminated = self.terminated.bind(py).clone();
        let truncated = self.truncated.bind(py).clone();
        Ok((observations, rewards, terminated, truncated))
    }

    /// Raises the `ActionError` `step(actions)` would raise for these actions (malformed, or
    /// not finite for an agent that acts), without stepping.
    fn check_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        self.read_step_actions(actions)?;
        self.inner.check_actions(&self.actions).py_err()
    }

    /// Rewrites and returns the (N, r, size) observations of the current states.
    pub(crate) fn observe<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let observations = self.observations.bind(py).clone();
        {
            let [n, r, size, _] = self.sizes();
            let mut guard = writer(&observations, "observations", &[n, r, size])?;
            let out = guard
                .as_slice_mut()
                .map_err(|_| slice_error("observations"))?;
            let inner = &mut self.inner;
            py.detach(|| inner.observe(out)).py_err()?;
        }
        Ok(observations)
    }

    /// The (N, state_size) global states (layout `state_layout`), for centralised critics.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let states = self.states.bind(py).clone();
        {
            let [n, _, _, state_size] = self.sizes();
            let mut guard = writer(&states, "states", &[n, state_size])?;
            let out = guard.as_slice_mut().map_err(|_| slice_error("states"))?;
            let inner = &self.inner;
            py.detach(|| inner.write_states(out)).py_err()?;
        }
        Ok(states)
    }

    /// (N, r, size) float32: last observations of the episodes that ended in the last step
    /// (rows of worlds with `reset` set; same_step mode only).
    #[getter]
    fn final_observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        self.final_observations.bind(py).clone()
    }
    /// (N, r) bool: the agent acted in the last step (its reward and flags are its own).
    #[getter]
    fn active<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        self.active.bind(py).clone()
    }
    /// (N,) bool: the world's episode ended in the last step.
    #[getter]
    fn episode_over<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.episode_over.bind(py).clone()
    }
    /// (N,) bool: the world was reset in the last call (observations are a new episode's).
    #[getter]
    fn reset_mask<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.reset.bind(py).clone()
    }
    /// (N, r) float64 rewards of the last step.
    #[getter]
    fn rewards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rewards.bind(py).clone()
    }
    /// (N, r) bool per-agent terminations after the last step.
    #[getter]
    fn terminated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        self.terminated.bind(py).clone()
    }
    /// (N,) bool truncations of the last step.
    #[getter]
    fn truncated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.truncated.bind(py).clone()
    }
    /// (N, r, size) float32 current observations.
    #[getter]
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        self.observations.bind(py).clone()
    }

    /// (N, r) bool: the UAV is still flying.
    fn alive<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let (n, r) = (self.inner.num_envs(), self.inner.num_agents());
        let mut data = Vec::with_capacity(n * r);
        for i in 0..n {
            data.extend_from_slice(self.inner.alive(i).py_err()?);
        }
        data.into_pyarray(py).reshape([n, r])
    }
    /// (N, r, 4) float64 configurations q = [x, y, z, yaw].
    fn configurations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (n, r) = (self.inner.num_envs(), self.inner.num_agents());
        let mut data = Vec::with_capacity(n * r * 4);
        for i in 0..n {
            let world = self.inner.world(i).py_err()?;
            for j in 0..r {
                data.extend(world.configuration(j).py_err()?);
            }
        }
        data.into_pyarray(py).reshape([n, r, 4])
    }
    /// (N,) float64 total entropy of each world's beliefs, bits.
    fn total_entropy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.per_world(py, |w| w.total_entropy())
    }
    /// (N,) float64 classification accuracy of each world.
    fn accuracy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.per_world(py, |w| w.accuracy())
    }
    /// (N,) uint64 steps taken in each world's current episode.
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u64>>> {
        self.per_world(py, |w| w.steps())
    }
    /// (N,) uint64 index of each world's current episode since the last seeded reset.
    fn episodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u64>>> {
        let values = (0..self.inner.num_envs())
            .map(|i| self.inner.episode(i))
            .collect::<rust_core::Result<Vec<u64>>>()
            .py_err()?;
        Ok(values.into_pyarray(py))
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    #[getter]
    fn num_agents(&self) -> usize {
        self.inner.num_agents()
    }
    #[getter]
    fn observation_size(&self) -> usize {
        self.inner.observation_size()
    }
    #[getter]
    fn state_size(&self) -> usize {
        self.inner.state_size()
    }
    #[getter]
    fn autoreset_mode(&self) -> &'static str {
        self.inner.mode().name()
    }
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed()
    }
    #[getter]
    fn scenario(&self) -> PyResult<PyScenario> {
        Ok(PyScenario {
            inner: self.inner.world(0).py_err()?.scenario().clone(),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "BatchWorld(num_envs={}, num_agents={}, autoreset_mode={:?}, threads={})",
            self.inner.num_envs(),
            self.inner.num_agents(),
            self.inner.mode().name(),
            self.inner.threads()
        )
    }
}

/// The seed of episode `episode` (0-based) of a world reset with `seed` (the batch's rule:
/// episode k of world i is `World.reset(episode_seed(seed, k), env_index=i)`).
#[pyfunction]
#[pyo3(name = "episode_seed")]
pub fn episode_seed_py(seed: u64, episode: u64) -> u64 {
    episode_seed(seed, episode)
}
