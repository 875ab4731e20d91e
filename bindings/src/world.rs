//! `uav_info_env._core.World`: the low-level multi-UAV world. One call per step crosses the
//! boundary; stepping releases the GIL; accessors return numpy arrays.
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rust_core::flight::CommandKind;
use rust_core::world::{StepOutcome, World};

use rust_core::observation::{agent_layout, state_layout, ObservationScratch};

use crate::actions::read_actions;
use crate::errors::{parameter_error, IntoPyResult};
use crate::events::event_dict;
use crate::observation::{observation_buffer, observe_into, state_into};
use crate::scenario::PyScenario;
use crate::signals::Signals;

/// Two (num_targets,) bool arrays.
type BoolPair<'py> = (Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>);

/// The world of a scenario: reset(seed), step(actions), and array accessors.
#[pyclass(name = "World", module = "uav_info_env._core")]
pub struct PyWorld {
    pub(crate) inner: World,
    observation_scratch: ObservationScratch,
    /// Sizes of the agent observation and of the global state (fixed by the scenario).
    observation_size: usize,
    state_size: usize,
    /// The ParallelEnv's stacked actions and its step's outcome (`agent_step.rs`), reused.
    pub(crate) action_rows: Vec<[f64; 4]>,
    pub(crate) outcome: StepOutcome,
}

fn rows<'py>(py: Python<'py>, data: Vec<f64>, width: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = data.len() / width.max(1);
    data.into_pyarray(py).reshape([n, width])
}

/// `q` if given (every entry finite and within ±`DIVERGENCE_DISTANCE`, the farthest a vehicle
/// flies, else a `ParameterError` naming `q[i]`), else UAV `uav`'s current configuration.
fn configuration_or_current(world: &World, uav: usize, q: Option<[f64; 4]>) -> PyResult<[f64; 4]> {
    let bound = rust_core::flight::DIVERGENCE_DISTANCE;
    match q {
        Some(q) => {
            if let Some(i) = q.iter().position(|v| !(v.is_finite() && v.abs() <= bound)) {
                return Err(parameter_error(
                    &format!("q[{i}]"),
                    format!("must be finite and within ±{bound:e}, got {}", q[i]),
                ));
            }
            Ok(q)
        }
        None => world.configuration(uav).py_err(),
    }
}

impl PyWorld {
    /// Wraps an engine world (observation sizes from its scenario).
    pub(crate) fn from_world(inner: World) -> Self {
        PyWorld {
            observation_scratch: ObservationScratch::default(),
            observation_size: agent_layout(inner.scenario()).size(),
            state_size: state_layout(inner.scenario()).size(),
            action_rows: Vec::new(),
            outcome: StepOutcome::default(),
            inner,
        }
    }

    /// One row of 4 per UAV, stacked as a (num_uavs, 4) array.
    fn per_uav_rows<'py>(
        &self,
        py: Python<'py>,
        row: impl Fn(&World, usize) -> rust_core::Result<[f64; 4]>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut data = Vec::with_capacity(4 * self.inner.num_uavs());
        for j in 0..self.inner.num_uavs() {
            data.extend(row(&self.inner, j).py_err()?);
        }
        rows(py, data, 4)
    }

    pub(crate) fn per_target<T>(
        &self,
        f: impl Fn(usize) -> rust_core::Result<T>,
    ) -> PyResult<Vec<T>> {
        (0..self.inner.num_targets())
            .map(&f)
            .collect::<rust_core::Result<_>>()
            .py_err()
    }
}

#[pymethods]
impl PyWorld {
    #[new]
    fn new(scenario: PyRef<'_, PyScenario>) -> PyResult<Self> {
        Ok(PyWorld {
            inner: World::new(scenario.inner.clone()).py_err()?,
            observation_scratch: ObservationScratch::default(),
            observation_size: agent_layout(&scenario.inner).size(),
            state_size: state_layout(&scenario.inner).size(),
            action_rows: Vec::new(),
            outcome: StepOutcome::default(),
        })
    }

    /// New episode from `seed` on the stream `env_index` (ChaCha8; same pair ⇒ same episode).
    #[pyo3(signature = (seed, env_index = 0))]
    fn reset(&mut self, py: Python<'_>, seed: u64, env_index: u64) {
        let world = &mut self.inner;
        py.detach(|| world.reset_indexed(seed, env_index));
    }

    /// One decision step. `actions`: array-like of shape (num_uavs, 4), float64 or float32, in
    /// [-1, 1]. Ctrl-C during a long step raises KeyboardInterrupt with the world as before. Returns a dict: rewards (per agent, `step_rewards`), information_gain, distance_flown, thrust_impulse (float64 arrays
    /// per UAV), collided and budget_spent (bool arrays: the UAV left play this step by a
    /// collision, or by reaching the scenario's `budget.distance`), events (list of dicts),
    /// terminated, truncated.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let r = self.inner.num_uavs();
        let values = read_actions(actions, &[r, 4], "actions")?;
        let rows: Vec<[f64; 4]> = values
            .chunks_exact(4)
            .map(|row| [row[0], row[1], row[2], row[3]])
            .collect();
        let world = &mut self.inner;
        let mut outcome = StepOutcome::default();
        let mut signals = Signals::default();
        let result = py.detach(|| {
            world.step_into_interruptible(&rows, &mut outcome, &mut || signals.interrupted())
        });
        signals.result(result)?;
        let d = PyDict::new(py);
        d.set_item(
            "rewards",
            self.inner.last_rewards().to_vec().into_pyarray(py),
        )?;
        d.set_item(
            "information_gain",
            outcome.information_gain.into_pyarray(py),
        )?;
        d.set_item("distance_flown", outcome.distance_flown.into_pyarray(py))?;
        d.set_item("thrust_impulse", outcome.thrust_impulse.into_pyarray(py))?;
        d.set_item("collided", outcome.collided.into_pyarray(py))?;
        d.set_item("budget_spent", outcome.budget_spent.into_pyarray(py))?;
        let events = PyList::empty(py);
        for event in &outcome.events {
            events.append(event_dict(py, event)?)?;
        }
        d.set_item("events", events)?;
        d.set_item("terminated", outcome.terminated)?;
        d.set_item("truncated", outcome.truncated)?;
        Ok(d)
    }

    /// Every agent's observation (float32, (num_uavs, size); layout: `observation_layout`).
    /// With `out`, writes into that C-contiguous buffer in place and returns it.
    #[pyo3(signature = (out = None))]
    fn observe<'py>(
        &mut self,
        py: Python<'py>,
        out: Option<Bound<'py, PyArray2<f32>>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let out = out.unwrap_or_else(|| observation_buffer(py, &self.inner, self.observation_size));
        observe_into(
            py,
            &self.inner,
            self.observation_size,
            &mut self.observation_scratch,
            out.try_readwrite()
                .map_err(|e| parameter_error("out", format!("must be a writeable array ({e})")))?,
        )?;
        Ok(out)
    }

    /// The global state (float32, (size,); layout: `state_layout`), into `out` if given.
    #[pyo3(signature = (out = None))]
    fn state<'py>(
        &self,
        py: Python<'py>,
        out: Option<Bound<'py, PyArray1<f32>>>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let out = out.unwrap_or_else(|| PyArray1::zeros(py, self.state_size, false));
        let writer = out
            .try_readwrite()
            .map_err(|e| parameter_error("out", format!("must be a writeable array ({e})")))?;
        state_into(&self.inner, self.state_size, writer)?;
        Ok(out)
    }

    /// Overrides UAV `uav`'s action type ("accel", "velocity", "waypoint", "thrust_torque").
    fn set_command_kind(&mut self, uav: usize, kind: &str) -> PyResult<()> {
        let kind: CommandKind = kind.parse().py_err()?;
        self.inner.set_command_kind(uav, kind).py_err()
    }

    #[getter]
    fn num_uavs(&self) -> usize {
        self.inner.num_uavs()
    }
    #[getter]
    fn num_targets(&self) -> usize {
        self.inner.num_targets()
    }
    #[getter]
    fn num_obstacles(&self) -> usize {
        self.inner.num_obstacles()
    }
    #[getter]
    fn num_classes(&self) -> usize {
        self.inner.scenario().num_classes
    }
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    #[getter]
    fn terminated(&self) -> bool {
        self.inner.terminated()
    }
    #[getter]
    fn truncated(&self) -> bool {
        self.inner.truncated()
    }
    #[getter]
    fn total_entropy(&self) -> f64 {
        self.inner.total_entropy()
    }
    #[getter]
    fn accuracy(&self) -> f64 {
        self.inner.accuracy()
    }
    #[getter]
    fn measurements(&self) -> u64 {
        self.inner.measurements()
    }
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario {
            inner: self.inner.scenario().clone(),
        }
    }

    /// (num_uavs, 4) configurations q = [x, y, z, yaw].
    fn configurations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.per_uav_rows(py, |w, j| w.configuration(j))
    }

    /// (num_uavs, 4) configuration rates q'.
    fn configuration_rates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.per_uav_rows(py, |w, j| w.configuration_rate(j))
    }

    /// (num_uavs, 4) attitudes as quaternions [w, x, y, z].
    fn attitudes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.per_uav_rows(py, |w, j| {
            let q = w.uav_state(j)?.attitude;
            Ok([q.w, q.i, q.j, q.k])
        })
    }

    /// (num_uavs,) bool: still flying.
    fn alive<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.inner.alive().into_pyarray(py)
    }

    /// (num_targets,) entropies of the team's beliefs (the union of all knowledge), bits.
    fn entropies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.per_target(|t| self.inner.entropy(t))?.into_pyarray(py))
    }

    /// (num_uavs, num_targets) information value of each target for each UAV on its own
    /// beliefs, bits (0 once measured by that UAV unless re-measurement is allowed, 0 for
    /// targets it does not know of).
    fn information_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = self.inner.num_targets();
        let mut data = Vec::with_capacity(m * self.inner.num_uavs());
        for j in 0..self.inner.num_uavs() {
            for t in 0..m {
                data.push(self.inner.information_value(j, t).py_err()?);
            }
        }
        rows(py, data, m)
    }

    /// (num_uavs, num_targets) bool: UAV j has measured target t.
    fn measured_by<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let m = self.inner.num_targets();
        let mut data = Vec::with_capacity(m * self.inner.num_uavs());
        for j in 0..self.inner.num_uavs() {
            for t in 0..m {
                data.push(self.inner.measured_by(j, t).py_err()?);
            }
        }
        let r = self.inner.num_uavs();
        data.into_pyarray(py).reshape([r, m])
    }

    /// What UAV `uav` sees of each target from where it is now: `(in_fov, line_of_sight)`, two
    /// (num_targets,) bool arrays. `in_fov`: its FOV intersects the target; `line_of_sight`:
    /// the segment from its sensor to the target's centre crosses no obstacle. It could measure
    /// the targets where both hold (dwell, knowledge and earlier readings aside). A diagnostic:
    /// policies are not given it.
    fn target_views<'py>(&self, py: Python<'py>, uav: usize) -> PyResult<BoolPair<'py>> {
        let views = self.inner.target_views(uav).py_err()?;
        let in_fov: Vec<bool> = views.iter().map(|v| v.in_fov).collect();
        let line_of_sight: Vec<bool> = views.iter().map(|v| v.line_of_sight).collect();
        Ok((in_fov.into_pyarray(py), line_of_sight.into_pyarray(py)))
    }

    /// (num_targets,) bool: known (a priori or discovered).
    fn target_known<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        Ok(self
            .per_target(|t| self.inner.target_known(t))?
            .into_pyarray(py))
    }

    /// (num_targets,) int64 true classes of this episode (for evaluation; hidden from policies).
    fn true_classes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        Ok(self
            .per_target(|t| self.inner.true_class(t))?
            .into_pyarray(py))
    }

    /// (num_targets,) int64 MAP classes of the shared beliefs.
    fn map_classes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        Ok(self
            .per_target(|t| self.inner.belief(t).map(|b| b.map_class()))?
            .into_pyarray(py))
    }

    /// (num_targets, 3) target centres, m.
    fn target_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut data = Vec::new();
        for t in 0..self.inner.num_targets() {
            let p = self.inner.target_pose(t).py_err()?.translation.vector;
            data.extend([p.x, p.y, p.z]);
        }
        rows(py, data, 3)
    }

    /// (num_obstacles, 3) current obstacle centres, m.
    fn obstacle_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut data = Vec::new();
        for o in 0..self.inner.num_obstacles() {
            let p = self.inner.obstacle_pose(o).py_err()?.translation.vector;
            data.extend([p.x, p.y, p.z]);
        }
        rows(py, data, 3)
    }

    /// (num_obstacles,) bool: known (a priori or discovered).
    fn obstacle_known<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let known = (0..self.inner.num_obstacles())
            .map(|o| self.inner.obstacle_known(o))
            .collect::<rust_core::Result<Vec<_>>>()
            .py_err()?;
        Ok(known.into_pyarray(py))
    }

    /// The shared belief of target `target`, (num_classes,) PMF.
    fn belief<'py>(&self, py: Python<'py>, target: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self
            .inner
            .belief(target)
            .py_err()?
            .probabilities()
            .to_vec()
            .into_pyarray(py))
    }

    /// rho(q) of eq. (11) and its gradient over q: (distance m, (4,) gradient) between UAV
    /// `uav`'s FOV placed at `q` (default: where it is) and target `target`.
    #[pyo3(signature = (uav, target, q = None))]
    fn target_distance<'py>(
        &self,
        py: Python<'py>,
        uav: usize,
        target: usize,
        q: Option<[f64; 4]>,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
        let q = configuration_or_current(&self.inner, uav, q)?;
        let d = self.inner.target_distance(uav, target, &q).py_err()?;
        Ok((d.distance, d.gradient.to_vec().into_pyarray(py)))
    }

    /// zeta(q) of eq. (10) and its gradient: distance between UAV `uav`'s body at `q` (default:
    /// where it is) and obstacle `obstacle` where it is now.
    #[pyo3(signature = (uav, obstacle, q = None))]
    fn obstacle_distance<'py>(
        &self,
        py: Python<'py>,
        uav: usize,
        obstacle: usize,
        q: Option<[f64; 4]>,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>)> {
        let q = configuration_or_current(&self.inner, uav, q)?;
        let d = self
            .inner
            .obstacle_distance(uav, obstacle, &q, f64::MAX)
            .py_err()?;
        Ok((d.distance, d.gradient.to_vec().into_pyarray(py)))
    }

    /// The world as a short string.
    fn __repr__(&self) -> String {
        format!("{:?}", self.inner)
    }
}
