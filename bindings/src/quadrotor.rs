//! `uav_info_env.Quadrotor`: one vehicle of the flight engine, for examples and control
//! research. Stepping releases the GIL.
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rust_core::flight::{
    AirframeParams, Command, CommandKind, CommandLimits, DynamicsMode, Vehicle, VehicleState,
    DEFAULT_PHYSICS_DT,
};

use crate::actions::read_actions;
use crate::errors::{parameter_error, IntoPyResult};

/// Most physics sub-steps of one `step` call.
const MAX_SUBSTEPS: u64 = 1_000_000_000;
/// Most sub-steps of one `step(record=True)` call (each records 21 float64: 168 MB at the bound).
const MAX_RECORDED_SUBSTEPS: u64 = 1_000_000;
/// Sub-steps flown between two checks for Ctrl-C.
const SUBSTEPS_PER_SIGNAL_CHECK: u64 = 20_000;
use crate::serde_dict::{from_py_dict, to_py_dict};

/// One quadrotor: airframe, reference smoother, geometric controller and eq. (1) rigid body
/// (mode "full"), or the eq. (2) planning model (mode "kinematic").
#[pyclass(name = "Quadrotor", module = "uav_info_env")]
pub struct PyQuadrotor {
    pub(crate) vehicle: Vehicle,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) time: f64,
}

fn finite_vector<const N: usize>(values: Vec<f64>, name: &str) -> PyResult<[f64; N]> {
    let array: [f64; N] = values.try_into().map_err(|v: Vec<f64>| {
        parameter_error(name, format!("must have {N} entries, got {}", v.len()))
    })?;
    if let Some(i) = array.iter().position(|x| !x.is_finite()) {
        return Err(parameter_error(
            &format!("{name}[{i}]"),
            format!("must be finite, got {}", array[i]),
        ));
    }
    Ok(array)
}

fn vector_to_py<'py>(py: Python<'py>, v: &Vector3<f64>) -> Bound<'py, PyArray1<f64>> {
    vec![v.x, v.y, v.z].into_pyarray(py)
}

/// The per-sub-step trajectory recorded by `step(..., record=True)`.
#[derive(Default)]
struct Recording {
    time: Vec<f64>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    quaternion: Vec<f64>,
    body_rate: Vec<f64>,
    thrust: Vec<f64>,
    torque: Vec<f64>,
    reference_position: Vec<f64>,
    yaw: Vec<f64>,
}

impl Recording {
    fn push(&mut self, time: f64, vehicle: &Vehicle) {
        let s = vehicle.state();
        let q = s.attitude.quaternion();
        let (thrust, torque) = vehicle.last_thrust_torque();
        self.time.push(time);
        self.position.extend(s.position.iter());
        self.velocity.extend(s.velocity.iter());
        self.quaternion.extend([q.w, q.i, q.j, q.k]);
        self.body_rate.extend(s.body_rate.iter());
        self.thrust.push(thrust);
        self.torque.extend(torque.iter());
        let r = vehicle
            .reference()
            .map_or(Vector3::repeat(f64::NAN), |r| r.position);
        self.reference_position.extend(r.iter());
        self.yaw.push(vehicle.configuration()[3]);
    }

    fn into_py<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        let n = self.time.len();
        let matrix = |data: Vec<f64>, width: usize| data.into_pyarray(py).reshape([n, width]);
        dict.set_item("time", self.time.into_pyarray(py))?;
        dict.set_item("position", matrix(self.position, 3)?)?;
        dict.set_item("velocity", matrix(self.velocity, 3)?)?;
        dict.set_item("quaternion", matrix(self.quaternion, 4)?)?;
        dict.set_item("body_rate", matrix(self.body_rate, 3)?)?;
        dict.set_item("thrust", self.thrust.into_pyarray(py))?;
        dict.set_item("torque", matrix(self.torque, 3)?)?;
        dict.set_item("reference_position", matrix(self.reference_position, 3)?)?;
        dict.set_item("yaw", self.yaw.into_pyarray(py))?;
        Ok(dict)
    }
}

#[pymethods]
impl PyQuadrotor {
    /// `Quadrotor(params=None, physics_dt=0.005, limits=None, mode="full", seed=0)`.
    ///
    /// `params`: dict of AirframeParams fields (nested dicts for `controller` and
    /// `process_noise`); `limits`: dict of CommandLimits fields (default: the defaults with the
    /// airframe's thrust and torque limits); `seed` seeds the process noise (ChaCha8).
    #[new]
    #[pyo3(signature = (params = None, physics_dt = DEFAULT_PHYSICS_DT, limits = None, mode = "full", seed = 0))]
    fn new(
        params: Option<&Bound<'_, PyAny>>,
        physics_dt: f64,
        limits: Option<&Bound<'_, PyAny>>,
        mode: &str,
        seed: u64,
    ) -> PyResult<Self> {
        let params: AirframeParams = match params {
            Some(p) if !p.is_none() => from_py_dict(p, "params")?,
            _ => AirframeParams::default(),
        };
        let limits: CommandLimits = match limits {
            Some(l) if !l.is_none() => from_py_dict(l, "limits")?,
            _ => CommandLimits::for_airframe(&params),
        };
        let mode: DynamicsMode = mode.parse().py_err()?;
        let vehicle = Vehicle::new(params, limits, mode, physics_dt).py_err()?;
        Ok(PyQuadrotor {
            vehicle,
            rng: ChaCha8Rng::seed_from_u64(seed),
            time: 0.0,
        })
    }

    /// At rest at `position` (3 floats) with heading `yaw` (rad), holding that pose; time 0.
    #[pyo3(signature = (position, yaw = 0.0))]
    fn reset(&mut self, position: Vec<f64>, yaw: f64) -> PyResult<()> {
        let p = finite_vector::<3>(position, "position")?;
        if !yaw.is_finite() {
            return Err(parameter_error("yaw", format!("must be finite, got {yaw}")));
        }
        self.vehicle.reset(Vector3::from(p), yaw);
        self.time = 0.0;
        Ok(())
    }

    /// Places the vehicle in the given state (quaternion [w, x, y, z], normalised here) and
    /// makes it hold that position.
    #[pyo3(signature = (position, velocity = None, quaternion = None, body_rate = None))]
    fn set_state(
        &mut self,
        position: Vec<f64>,
        velocity: Option<Vec<f64>>,
        quaternion: Option<Vec<f64>>,
        body_rate: Option<Vec<f64>>,
    ) -> PyResult<()> {
        let position = Vector3::from(finite_vector::<3>(position, "position")?);
        let velocity = Vector3::from(finite_vector::<3>(
            velocity.unwrap_or(vec![0.0; 3]),
            "velocity",
        )?);
        let [w, x, y, z] =
            finite_vector::<4>(quaternion.unwrap_or(vec![1.0, 0.0, 0.0, 0.0]), "quaternion")?;
        let q = Quaternion::new(w, x, y, z);
        if q.norm() < 1e-9 {
            return Err(parameter_error("quaternion", "must not be zero"));
        }
        let body_rate = Vector3::from(finite_vector::<3>(
            body_rate.unwrap_or(vec![0.0; 3]),
            "body_rate",
        )?);
        self.vehicle
            .set_state(VehicleState {
                position,
                velocity,
                attitude: UnitQuaternion::from_quaternion(q),
                body_rate,
            })
            .py_err()
    }

    /// Holds `command` (4 floats in physical units; see the README) of `command_kind`
    /// ("accel", "velocity", "waypoint", "thrust_torque") for `duration` seconds, rounded to a
    /// whole number (≥ 1) of physics sub-steps. With `record=True` returns a dict of per-sub-step
    /// arrays (time, position, velocity, quaternion, body_rate, thrust, torque,
    /// reference_position, yaw); otherwise None.
    #[pyo3(signature = (command_kind, command, duration, record = false))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        command_kind: &str,
        command: &Bound<'py, PyAny>,
        duration: f64,
        record: bool,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let kind: CommandKind = command_kind.parse().py_err()?;
        let values = read_actions(command, &[4], "command")?;
        let components = [values[0], values[1], values[2], values[3]];
        if !(duration.is_finite() && duration > 0.0) {
            return Err(parameter_error(
                "duration",
                format!("must be finite and > 0, got {duration}"),
            ));
        }
        let dt = self.vehicle.physics_dt();
        let substeps = ((duration / dt).round()).max(1.0);
        if substeps > MAX_SUBSTEPS as f64 {
            return Err(parameter_error(
                "duration",
                format!("is more than {MAX_SUBSTEPS} physics sub-steps"),
            ));
        }
        let substeps = substeps as u64;
        if record && substeps > MAX_RECORDED_SUBSTEPS {
            return Err(parameter_error(
                "duration",
                format!("with record=True is more than {MAX_RECORDED_SUBSTEPS} recorded sub-steps"),
            ));
        }
        // A bad command is an ActionError, as a bad action is in World.step (one policy).
        self.vehicle
            .set_command(Command::from_components(kind, components))
            .map_err(|e| match e {
                rust_core::Error::InvalidParameter { field, message } => {
                    rust_core::Error::InvalidAction {
                        agent: field,
                        message,
                    }
                }
                other => other,
            })
            .py_err()?;
        // Chunks of sub-steps with the GIL released, Ctrl-C checked between them (an interrupt
        // keeps the sub-steps already flown: `time` says how far the vehicle got).
        let mut recording = record.then(Recording::default);
        let mut done = 0;
        while done < substeps {
            let chunk = (substeps - done).min(SUBSTEPS_PER_SIGNAL_CHECK);
            let (vehicle, rng, start) = (&mut self.vehicle, &mut self.rng, self.time);
            let recording = &mut recording;
            py.detach(|| {
                for k in 1..=chunk {
                    vehicle.substep(rng);
                    if let Some(r) = recording.as_mut() {
                        r.push(start + k as f64 * dt, vehicle);
                    }
                }
            });
            done += chunk;
            self.time = start + chunk as f64 * dt;
            py.check_signals()?;
        }
        recording.map(|r| r.into_py(py)).transpose()
    }

    /// True once a sub-step has diverged (non-finite or runaway state; see the engine's
    /// `Vehicle::substep`): the vehicle then stays at its last sound state until `reset`.
    #[getter]
    fn diverged(&self) -> bool {
        self.vehicle.diverged()
    }

    /// The state as numpy arrays: position, velocity (m, m/s, world z up), quaternion
    /// [w, x, y, z] and rotation_matrix (body → world), body_rate (rad/s), plus yaw (rad) and
    /// time (s since reset).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.vehicle.state();
        let q = s.attitude.quaternion();
        let r = s.attitude.to_rotation_matrix().into_inner();
        let rows: Vec<f64> = (0..3)
            .flat_map(|i| (0..3).map(move |j| r[(i, j)]))
            .collect();
        let dict = PyDict::new(py);
        dict.set_item("position", vector_to_py(py, &s.position))?;
        dict.set_item("velocity", vector_to_py(py, &s.velocity))?;
        dict.set_item("quaternion", vec![q.w, q.i, q.j, q.k].into_pyarray(py))?;
        let matrix: Bound<'py, PyArray2<f64>> = rows.into_pyarray(py).reshape([3, 3])?;
        dict.set_item("rotation_matrix", matrix)?;
        dict.set_item("body_rate", vector_to_py(py, &s.body_rate))?;
        dict.set_item("yaw", self.vehicle.configuration()[3])?;
        dict.set_item("time", self.time)?;
        Ok(dict)
    }

    /// q = [x, y, z, yaw], yaw in (-π, π].
    #[getter]
    fn configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.vehicle.configuration().to_vec().into_pyarray(py)
    }

    /// q' = [vx, vy, vz, yaw rate].
    #[getter]
    fn configuration_rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.vehicle.configuration_rate().to_vec().into_pyarray(py)
    }

    /// (thrust N, torque N·m array) applied during the last sub-step.
    #[getter]
    fn last_thrust_torque<'py>(&self, py: Python<'py>) -> (f64, Bound<'py, PyArray1<f64>>) {
        let (thrust, torque) = self.vehicle.last_thrust_torque();
        (thrust, vector_to_py(py, &torque))
    }

    /// The airframe parameters as a (nested) dict.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_dict(py, self.vehicle.params())
    }

    /// The command limits as a dict.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_dict(py, self.vehicle.limits())
    }

    /// The physics sub-step (s).
    #[getter]
    fn physics_dt(&self) -> f64 {
        self.vehicle.physics_dt()
    }

    /// "full" or "kinematic".
    #[getter]
    fn mode(&self) -> &'static str {
        match self.vehicle.mode() {
            DynamicsMode::Full => "full",
            DynamicsMode::Kinematic => "kinematic",
        }
    }

    fn __repr__(&self) -> String {
        let p = self.vehicle.state().position;
        format!(
            "Quadrotor(mode={:?}, physics_dt={}, position=[{:.3}, {:.3}, {:.3}], time={:.3})",
            self.mode(),
            self.vehicle.physics_dt(),
            p.x,
            p.y,
            p.z,
            self.time
        )
    }
}
