//! Copying, pickling and snapshots of the stateful engine objects: `copy()` / `copy.copy` /
//! `copy.deepcopy` clone the Rust state (an independent object, the cheapest branch);
//! `snapshot()` / `restore(bytes)` / `from_snapshot(bytes)` use rust_core's versioned snapshot
//! format; `pickle` goes through the same bytes (`__reduce__`). Bad bytes raise `SnapshotError`
//! and change nothing.
use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rand_chacha::ChaCha8Rng;
use rust_core::batch::{BatchTeams, BatchWorld};
use rust_core::flight::{AirframeParams, CommandLimits, DynamicsMode, Vehicle, VehicleMotion};
use rust_core::info::{Belief, SensorModel};
use rust_core::policies::{ApfTeam, LookaheadTeam};
use rust_core::snapshot::{decode, encode, Kind};
use rust_core::world::World;

use crate::baselines::{PyBatchTeams, Teams};
use crate::belief::PyBelief;
use crate::errors::{to_py_err, IntoPyResult};
use crate::policy::PyApfTeam;
use crate::quadrotor::PyQuadrotor;
use crate::sensor_model::PySensorModel;
use crate::vector::PyBatchWorld;
use crate::world::PyWorld;

/// `copy()`, `__copy__`, `__deepcopy__` (`$copy`: a clone of the Rust state) and `__reduce__`
/// (pickle as `Class.from_snapshot(self.snapshot())`) for a class with those two methods.
macro_rules! copy_and_pickle {
    ($class:ident, $copy:expr) => {
        #[pymethods]
        impl $class {
            /// An independent copy in the same state.
            fn copy(&self) -> $class {
                ($copy)(self)
            }

            fn __copy__(&self) -> $class {
                self.copy()
            }

            fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> $class {
                self.copy()
            }

            fn __reduce__<'py>(
                &self,
                py: Python<'py>,
            ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
                let constructor = py.get_type::<$class>().getattr("from_snapshot")?;
                Ok((constructor, (self.snapshot(py)?,)))
            }
        }
    };
}

copy_and_pickle!(PyWorld, |w: &PyWorld| PyWorld::from_world(w.inner.clone()));
copy_and_pickle!(PyApfTeam, |t: &PyApfTeam| PyApfTeam {
    inner: t.inner.clone()
});
copy_and_pickle!(PyBatchTeams, |t: &PyBatchTeams| PyBatchTeams::from_teams(
    t.inner.clone()
));
copy_and_pickle!(PyQuadrotor, |q: &PyQuadrotor| PyQuadrotor {
    vehicle: q.vehicle.clone(),
    rng: q.rng.clone(),
    time: q.time,
});

#[pymethods]
impl PyWorld {
    /// The complete state (scenario + episode) as versioned bytes.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = self.inner.snapshot().py_err()?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Puts this world in the state of `data` (from `snapshot()`); with the same scenario only
    /// the episode state is replaced, otherwise the world becomes one of the snapshot's scenario
    /// (its sizes, observation and state layouts included). `SnapshotError` on bad bytes, and
    /// then nothing changed.
    fn restore(&mut self, py: Python<'_>, data: &[u8]) -> PyResult<()> {
        let before: *const _ = self.inner.scenario();
        let world = &mut self.inner;
        py.detach(|| world.restore(data)).py_err()?;
        if !std::ptr::eq(before, self.inner.scenario()) {
            *self = PyWorld::from_world(self.inner.clone());
        }
        Ok(())
    }

    /// A new world in the state of `data` (from `snapshot()`).
    #[staticmethod]
    fn from_snapshot(py: Python<'_>, data: &[u8]) -> PyResult<PyWorld> {
        let world = py.detach(|| World::from_snapshot(data)).py_err()?;
        Ok(PyWorld::from_world(world))
    }
}

#[pymethods]
impl PyApfTeam {
    /// Every planner's state (mode, timers, escape roadmap) and the sampler's generator as
    /// versioned bytes.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.inner.snapshot().py_err()?))
    }

    /// The team of `data` (from `snapshot()`).
    #[staticmethod]
    fn from_snapshot(data: &[u8]) -> PyResult<PyApfTeam> {
        Ok(PyApfTeam {
            inner: ApfTeam::from_snapshot(data).py_err()?,
        })
    }
}

#[pymethods]
impl PyBatchTeams {
    /// The APF's or the look-ahead's teams' state as versioned bytes (the other grid
    /// baselines' teams are not snapshotted: `SnapshotError`).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        match &self.inner {
            Teams::Apf(teams) => Ok(PyBytes::new(py, &teams.snapshot().py_err()?)),
            Teams::Lookahead(teams) => Ok(PyBytes::new(py, &teams.snapshot().py_err()?)),
            Teams::Grid(_) => Err(rust_core::Error::Snapshot(
                "only the APF's and the look-ahead's batched teams have snapshots".into(),
            ))
            .py_err(),
        }
    }

    /// The APF or look-ahead teams of `data` (from `snapshot()`).
    #[staticmethod]
    fn from_snapshot(data: &[u8]) -> PyResult<PyBatchTeams> {
        let teams = match rust_core::snapshot::peek_kind(data) {
            Some(Kind::BatchLookahead) => {
                Teams::Lookahead(BatchTeams::<LookaheadTeam>::from_snapshot(data).py_err()?)
            }
            _ => Teams::Apf(BatchTeams::<ApfTeam>::from_snapshot(data).py_err()?),
        };
        Ok(PyBatchTeams::from_teams(teams))
    }
}

/// A pickled batch's output buffers (the last step's results), carried in the snapshot format
/// (under its checksum) and checked against the batch on load.
#[derive(serde::Serialize, serde::Deserialize)]
struct BatchOutputs {
    observations: Vec<f32>,
    final_observations: Vec<f32>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    active: Vec<bool>,
    truncated: Vec<bool>,
    episode_over: Vec<bool>,
    reset: Vec<bool>,
    states: Vec<f32>,
}

fn flat<T: numpy::Element + Copy>(array: &Bound<'_, PyAny>) -> PyResult<Vec<T>> {
    let array = array.cast::<numpy::PyArrayDyn<T>>()?.readonly();
    Ok(array.as_array().iter().copied().collect())
}

fn copy_into<T: numpy::Element + Copy>(
    array: &Bound<'_, PyAny>,
    name: &str,
    values: &[T],
) -> PyResult<()> {
    let array = array.cast::<numpy::PyArrayDyn<T>>()?;
    let mut guard = array
        .try_readwrite()
        .map_err(|e| crate::errors::parameter_error(name, format!("not writeable ({e})")))?;
    guard
        .as_slice_mut()
        .map_err(|_| crate::errors::parameter_error(name, "not C-contiguous"))?
        .copy_from_slice(values);
    Ok(())
}

impl BatchOutputs {
    fn of(batch: &PyBatchWorld, py: Python<'_>) -> PyResult<BatchOutputs> {
        let [o, f, rw, t, a, tr, e, rs, st] = batch.buffers(py).map(|(_, array)| array);
        Ok(BatchOutputs {
            observations: flat(&o)?,
            final_observations: flat(&f)?,
            rewards: flat(&rw)?,
            terminated: flat(&t)?,
            active: flat(&a)?,
            truncated: flat(&tr)?,
            episode_over: flat(&e)?,
            reset: flat(&rs)?,
            states: flat(&st)?,
        })
    }

    /// Checks every length against the batch's sizes and every float for finiteness.
    fn check(&self, [n, r, size, state_size]: [usize; 4]) -> rust_core::Result<()> {
        let lengths = [
            ("observations", self.observations.len(), n * r * size),
            (
                "final_observations",
                self.final_observations.len(),
                n * r * size,
            ),
            ("rewards", self.rewards.len(), n * r),
            ("terminated", self.terminated.len(), n * r),
            ("active", self.active.len(), n * r),
            ("truncated", self.truncated.len(), n),
            ("episode_over", self.episode_over.len(), n),
            ("reset", self.reset.len(), n),
            ("states", self.states.len(), n * state_size),
        ];
        for (name, actual, expected) in lengths {
            rust_core::snapshot::check_len(name, actual, expected)?;
        }
        let floats = self
            .observations
            .iter()
            .chain(&self.final_observations)
            .chain(&self.states)
            .map(|&v| f64::from(v))
            .chain(self.rewards.iter().copied());
        rust_core::snapshot::check_finite("buffers", floats)
    }
}

#[pymethods]
impl PyBatchWorld {
    /// Every world's complete state and the batch's episode bookkeeping as versioned bytes
    /// (the output buffers are not included; pickling adds them).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.inner.snapshot().py_err()?))
    }

    /// Puts the batch in the state of `data` (from `snapshot()`) and refreshes `observations`.
    /// A snapshot of another scenario or number of worlds switches the batch to it, with new
    /// buffers of its shapes. `SnapshotError` on bad bytes, and then nothing changed.
    fn restore(&mut self, py: Python<'_>, data: &[u8]) -> PyResult<()> {
        let before = self.sizes();
        let batch = &mut self.inner;
        py.detach(|| batch.restore(data)).py_err()?;
        if self.sizes() != before {
            self.reallocate(py);
        }
        self.observe(py)?;
        Ok(())
    }

    /// A batch in the state of `data` (from `snapshot()`), stepped by `threads` threads.
    #[staticmethod]
    #[pyo3(signature = (data, threads = 0))]
    fn from_snapshot(py: Python<'_>, data: &[u8], threads: usize) -> PyResult<PyBatchWorld> {
        let inner = py
            .detach(|| BatchWorld::from_snapshot(data, threads))
            .py_err()?;
        let mut batch = PyBatchWorld::from_batch(py, inner);
        batch.observe(py)?;
        Ok(batch)
    }

    /// Pickles as `from_snapshot(snapshot(), threads)` plus the output buffers' contents (in the
    /// snapshot format, so a corrupted or forged buffer is refused on load).
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (Bound<'py, PyBytes>, usize),
        Bound<'py, PyBytes>,
    )> {
        let constructor = py.get_type::<PyBatchWorld>().getattr("from_snapshot")?;
        let outputs = encode(Kind::BatchOutputs, &BatchOutputs::of(self, py)?).py_err()?;
        Ok((
            constructor,
            (self.snapshot(py)?, self.inner.threads()),
            PyBytes::new(py, &outputs),
        ))
    }

    /// Copies the pickled buffers' contents into this batch's buffers, once all are checked.
    fn __setstate__(&self, py: Python<'_>, state: &[u8]) -> PyResult<()> {
        let outputs: BatchOutputs = decode(Kind::BatchOutputs, state).py_err()?;
        outputs.check(self.sizes()).py_err()?;
        let [o, f, rw, t, a, tr, e, rs, st] = self.buffers(py);
        copy_into(&o.1, o.0, &outputs.observations)?;
        copy_into(&f.1, f.0, &outputs.final_observations)?;
        copy_into(&rw.1, rw.0, &outputs.rewards)?;
        copy_into(&t.1, t.0, &outputs.terminated)?;
        copy_into(&a.1, a.0, &outputs.active)?;
        copy_into(&tr.1, tr.0, &outputs.truncated)?;
        copy_into(&e.1, e.0, &outputs.episode_over)?;
        copy_into(&rs.1, rs.0, &outputs.reset)?;
        copy_into(&st.1, st.0, &outputs.states)
    }
}

#[pymethods]
impl PyBelief {
    /// The PMF as versioned bytes.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.inner.snapshot().py_err()?))
    }

    /// The belief of `data` (from `snapshot()`), bit for bit.
    #[staticmethod]
    fn from_snapshot(data: &[u8]) -> PyResult<PyBelief> {
        Ok(PyBelief {
            inner: Belief::from_snapshot(data).py_err()?,
        })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let constructor = py.get_type::<PyBelief>().getattr("from_snapshot")?;
        Ok((constructor, (self.snapshot(py)?,)))
    }
}

#[pymethods]
impl PySensorModel {
    /// The model (class count, reading labels, likelihood matrix) as versioned bytes.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.inner.snapshot().py_err()?))
    }

    /// The model of `data` (from `snapshot()`), bit for bit; `description` is its repr.
    #[staticmethod]
    #[pyo3(signature = (data, description = String::from("SensorModel(restored)")))]
    fn from_snapshot(data: &[u8], description: String) -> PyResult<PySensorModel> {
        let inner = SensorModel::from_snapshot(data).py_err()?;
        Ok(PySensorModel::new(inner, description))
    }

    /// Immutable: a copy is the same object.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>, String))> {
        let constructor = py.get_type::<PySensorModel>().getattr("from_snapshot")?;
        Ok((constructor, (self.snapshot(py)?, self.description.clone())))
    }
}

/// A quadrotor's snapshot: its build (airframe, limits, mode, sub-step), its motion, the process
/// noise generator and the clock.
#[derive(serde::Serialize, serde::Deserialize)]
struct QuadrotorState {
    params: AirframeParams,
    limits: CommandLimits,
    mode: DynamicsMode,
    physics_dt: f64,
    motion: VehicleMotion,
    rng: ChaCha8Rng,
    time: f64,
}

#[pymethods]
impl PyQuadrotor {
    /// The complete state (build, motion, noise generator, time) as versioned bytes.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let v = &self.vehicle;
        let state = QuadrotorState {
            params: v.params().clone(),
            limits: v.limits().clone(),
            mode: v.mode(),
            physics_dt: v.physics_dt(),
            motion: v.motion(),
            rng: self.rng.clone(),
            time: self.time,
        };
        Ok(PyBytes::new(py, &encode(Kind::Vehicle, &state).py_err()?))
    }

    /// The quadrotor of `data` (from `snapshot()`): it flies on bit-identically.
    #[staticmethod]
    fn from_snapshot(data: &[u8]) -> PyResult<PyQuadrotor> {
        let state: QuadrotorState = decode(Kind::Vehicle, data).py_err()?;
        let invalid = |e: rust_core::Error| to_py_err(rust_core::Error::Snapshot(e.to_string()));
        let mut vehicle = Vehicle::new(state.params, state.limits, state.mode, state.physics_dt)
            .map_err(invalid)?;
        vehicle.set_motion(&state.motion).py_err()?;
        if !state.time.is_finite() {
            return Err(invalid(rust_core::Error::param("time", "must be finite")));
        }
        Ok(PyQuadrotor {
            vehicle,
            rng: state.rng,
            time: state.time,
        })
    }
}
