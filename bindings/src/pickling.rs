//! Copying, pickling and snapshots of the stateful engine objects: `copy()` / `copy.copy` /
//! `copy.deepcopy` clone the Rust state (an independent object, the cheapest branch);
//! `snapshot()` / `restore(bytes)` / `from_snapshot(bytes)` use rust_core's versioned snapshot
//! format; `pickle` goes through the same bytes (`__reduce__`). Bad bytes raise `SnapshotError`
//! and change nothing.
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use rand_chacha::ChaCha8Rng;
use rust_core::batch::{BatchApf, BatchWorld};
use rust_core::flight::{AirframeParams, CommandLimits, DynamicsMode, Vehicle, VehicleMotion};
use rust_core::info::{Belief, SensorModel};
use rust_core::policies::ApfTeam;
use rust_core::snapshot::{decode, encode, Kind};
use rust_core::world::World;

use crate::batch_apf::PyBatchApf;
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
copy_and_pickle!(PyBatchApf, |p: &PyBatchApf| PyBatchApf::from_planners(
    p.inner.clone()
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
    /// the episode state is replaced. `SnapshotError` on bad bytes, and then nothing changed.
    fn restore(&mut self, py: Python<'_>, data: &[u8]) -> PyResult<()> {
        let world = &mut self.inner;
        py.detach(|| world.restore(data)).py_err()?;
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
impl PyBatchApf {
    /// Every world's planner state as versioned bytes.
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.inner.snapshot().py_err()?))
    }

    /// The planners of `data` (from `snapshot()`).
    #[staticmethod]
    fn from_snapshot(data: &[u8]) -> PyResult<PyBatchApf> {
        Ok(PyBatchApf::from_planners(
            BatchApf::from_snapshot(data).py_err()?,
        ))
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
    /// `SnapshotError` on bad bytes, and then nothing changed.
    fn restore(&mut self, py: Python<'_>, data: &[u8]) -> PyResult<()> {
        let batch = &mut self.inner;
        py.detach(|| batch.restore(data)).py_err()?;
        let shape = [
            self.inner.num_worlds(),
            self.inner.num_agents(),
            self.inner.observation_size(),
        ];
        if self.buffers(py)[0]
            .1
            .getattr("shape")?
            .extract::<[usize; 3]>()?
            != shape
        {
            // Another scenario or number of worlds: buffers of the new shapes (rare: rebuild).
            let threads = self.inner.threads();
            let inner = py
                .detach(|| BatchWorld::from_snapshot(data, threads))
                .py_err()?;
            *self = PyBatchWorld::from_batch(py, inner);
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

    /// Pickles as `from_snapshot(snapshot(), threads)` plus the output buffers' contents.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (Bound<'py, PyBytes>, usize),
        Bound<'py, PyDict>,
    )> {
        let constructor = py.get_type::<PyBatchWorld>().getattr("from_snapshot")?;
        let buffers = PyDict::new(py);
        for (name, array) in self.buffers(py) {
            buffers.set_item(name, array.call_method0("copy")?)?;
        }
        Ok((
            constructor,
            (self.snapshot(py)?, self.inner.threads()),
            buffers,
        ))
    }

    /// Copies the pickled buffers' contents into this batch's buffers.
    fn __setstate__(&self, py: Python<'_>, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let copyto = py.import("numpy")?.getattr("copyto")?;
        for (name, array) in self.buffers(py) {
            let saved = state
                .get_item(name)?
                .ok_or_else(|| crate::errors::parameter_error("state", format!("no {name}")))?;
            copyto.call1((array, saved))?;
        }
        Ok(())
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
