//! One UAV: the command it holds and what it reports (docs/task.md, docs/environments.md); its
//! integration is in `vehicle/substep.rs`, its evolving state a [`VehicleMotion`] it owns.
use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};

use super::airframe::AirframeParams;
use super::command::{Command, CommandKind, CommandLimits};
use super::dynamics_mode::DynamicsMode;
use super::geometric_controller::{GeometricController, ThrustTorque};
use super::reference_smoother::{Reference, ReferenceSmoother, SmootherState, SmootherTarget};
use super::rigid_body::{wrap_angle, RigidBody, VehicleState};
use super::vehicle_limits::{check_actuator_limits, check_physics_dt};
use super::vehicle_motion::VehicleMotion;
use crate::{Error, Result};

// The sub-step integration reads the vehicle's private fields.
mod substep;

/// Default physics sub-step (s): 200 Hz, the scenarios' default too (PyFlyt runs 240 Hz, gym-pybullet-drones
/// 240 Hz); every flight test bound holds at it. The Crazyflie's own attitude loop runs at 500 Hz:
/// pass `physics_dt = 0.002` for that.
pub const DEFAULT_PHYSICS_DT: f64 = 0.005;

/// One quadrotor. `Clone + Send + Sync`, no global state: given the same calls and the same
/// random generator it evolves bit for bit identically.
///
/// **Full** mode (the paper's Fig. 1 chain): each command becomes a target of the
/// [`ReferenceSmoother`], whose output the [`GeometricController`] tracks; its saturated thrust
/// and torque drive the rigid body of eq. (1) (RK4, controller held over the sub-step).
/// `thrust_torque` commands bypass smoother and controller and drive eq. (1) directly.
///
/// **Kinematic** mode: eq. (2) ([`planning_model_step`](super::planning_model_step)) advanced
/// every sub-step with `u` chosen by command kind, then clamped per component to `±max_accel`
/// (`±max_yaw_accel` for θ) and so that the speed stays within `max_speed` (`max_yaw_rate`):
/// - accel: `u` is the command;
/// - velocity: `u = (q'_c − q') / dt`, i.e. the commanded rate is reached as fast as the
///   acceleration limit allows, without overshoot;
/// - waypoint: `u = ω² (q_goal − q) − 2 ω q'`, critically damped with ω the airframe's
///   `smoother_bandwidth` (`yaw_smoother_bandwidth` for θ), like the full model's reference;
/// - thrust_torque: rejected (there is no attitude to act on) with an error naming `command`.
///
/// After [`reset`](Self::reset) the vehicle holds its pose (a zero waypoint) until the first
/// [`set_command`](Self::set_command).
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    // The airframe and its limits never change after construction: shared by every clone (every
    // world of a batch flies the same copy), so the cache holds one copy, not one per world.
    params: Arc<AirframeParams>,
    limits: Arc<CommandLimits>,
    mode: DynamicsMode,
    physics_dt: f64,
    body: RigidBody,
    controller: GeometricController,
    smoother: ReferenceSmoother,
    motion: VehicleMotion,
}

impl Vehicle {
    /// A vehicle at rest at the origin. Errors name the invalid field: any airframe or limits
    /// field, `physics_dt` (finite, > 0), or `limits.max_thrust` / `limits.max_torque` above
    /// the airframe's (see [`CommandLimits::for_airframe`]).
    pub fn new(
        params: AirframeParams,
        limits: CommandLimits,
        mode: DynamicsMode,
        physics_dt: f64,
    ) -> Result<Vehicle> {
        params.validate()?;
        limits.validate()?;
        check_physics_dt(&params, mode, physics_dt)?;
        check_actuator_limits(&params, &limits)?;
        let c = &params.controller;
        let mut vehicle = Vehicle {
            body: RigidBody::new(params.mass, params.gravity, params.inertia_matrix()),
            controller: GeometricController::new(&params),
            smoother: ReferenceSmoother::new(
                c.smoother_bandwidth,
                c.yaw_smoother_bandwidth,
                physics_dt,
            ),
            motion: VehicleMotion {
                state: VehicleState::at_rest(Vector3::zeros(), 0.0),
                configuration: [0.0; 4],
                configuration_rate: [0.0; 4],
                command: Command::zero(CommandKind::Waypoint),
                target: None,
                goal: [0.0; 4],
                last_applied: ThrustTorque {
                    thrust: 0.0,
                    torque: Vector3::zeros(),
                },
                smoother: SmootherState::new(Vector3::zeros(), Vector3::zeros(), 0.0, 0.0),
                diverged: false,
            },
            params: Arc::new(params),
            limits: Arc::new(limits),
            mode,
            physics_dt,
        };
        vehicle.reset(Vector3::zeros(), 0.0);
        Ok(vehicle)
    }

    /// Puts the vehicle at rest at `position` with heading `yaw` (level in Full mode, q' = 0 in
    /// Kinematic mode), holding that pose.
    pub fn reset(&mut self, position: Vector3<f64>, yaw: f64) {
        let yaw = wrap_angle(yaw);
        self.motion.diverged = false;
        self.motion.state = VehicleState::at_rest(position, yaw);
        self.motion.configuration = [position.x, position.y, position.z, yaw];
        self.motion.configuration_rate = [0.0; 4];
        self.motion.smoother = SmootherState::new(position, Vector3::zeros(), yaw, 0.0);
        self.motion.target = None;
        self.motion.last_applied = ThrustTorque {
            thrust: self.params.hover_thrust(),
            torque: Vector3::zeros(),
        };
        self.set_command(Command::zero(CommandKind::Waypoint))
            .expect("a zero waypoint is valid in every mode");
    }

    /// Places the vehicle in `state` (e.g. a tilted, spinning start for recovery studies) and
    /// makes it hold the position there, like [`reset`](Self::reset). Kinematic mode keeps
    /// position, velocity, heading and `body_rate.z` as q, q'. Errors name a non-finite
    /// component (e.g. `state.body_rate[1]`).
    pub fn set_state(&mut self, state: VehicleState) -> Result<()> {
        let q = state.attitude.quaternion();
        let named = [
            ("state.position", state.position),
            ("state.velocity", state.velocity),
            ("state.body_rate", state.body_rate),
            ("state.attitude", q.imag()),
        ];
        for (name, vector) in named.iter() {
            if let Some(i) = vector.iter().position(|x| !x.is_finite()) {
                return Err(Error::param(format!("{name}[{i}]"), "must be finite"));
            }
        }
        if !q.w.is_finite() {
            return Err(Error::param("state.attitude", "must be finite"));
        }
        self.motion.diverged = false;
        self.motion.state = state;
        let (p, v) = (state.position, state.velocity);
        self.motion.configuration = [p.x, p.y, p.z, state.yaw()];
        self.motion.configuration_rate = [v.x, v.y, v.z, state.body_rate.z];
        self.motion.target = None;
        self.set_command(Command::zero(CommandKind::Waypoint))
    }

    /// Sets the command held from now on. Components beyond the limits are clamped (see
    /// [`CommandLimits`]); waypoints are relative to the pose at this call. Errors: a
    /// non-finite component (named, e.g. `command.velocity[2]`), or thrust_torque in
    /// Kinematic mode.
    pub fn set_command(&mut self, command: Command) -> Result<()> {
        command.check_finite()?;
        if self.mode == DynamicsMode::Kinematic && command.kind() == CommandKind::ThrustTorque {
            return Err(Error::param(
                "command",
                "thrust_torque commands need the full dynamics (mode \"full\"); the kinematic \
                 model has no attitude to apply a torque to",
            ));
        }
        let command = self.limits.clamp(command);
        self.motion.command = command;
        match self.mode {
            DynamicsMode::Full => self.set_full_target(&command),
            DynamicsMode::Kinematic => {
                if let Command::Waypoint { offset, yaw_offset } = command {
                    let q = &self.motion.configuration;
                    self.motion.goal = [
                        q[0] + offset.x,
                        q[1] + offset.y,
                        q[2] + offset.z,
                        q[3] + yaw_offset,
                    ];
                }
            }
        }
        Ok(())
    }

    fn set_full_target(&mut self, command: &Command) {
        if command.kind() == CommandKind::ThrustTorque {
            self.motion.target = None;
            return;
        }
        if self.motion.target.is_none() {
            // Engaging the controller (after reset or raw thrust/torque): start the reference
            // where the vehicle is, so that nothing jumps.
            let s = &self.motion.state;
            self.motion.smoother =
                SmootherState::new(s.position, s.velocity, s.yaw(), s.yaw_rate());
        }
        let target = match *command {
            Command::Waypoint { offset, yaw_offset } => {
                let reference_yaw = self.motion.smoother.reference().yaw;
                let goal_yaw = wrap_angle(self.motion.state.yaw() + yaw_offset);
                SmootherTarget::Position {
                    position: self.motion.state.position + offset,
                    yaw: reference_yaw + wrap_angle(goal_yaw - reference_yaw),
                }
            }
            Command::Velocity { velocity, yaw_rate } => {
                SmootherTarget::Velocity { velocity, yaw_rate }
            }
            // Re-derived every sub-step by the speed governor.
            Command::Accel { accel, yaw_accel } => SmootherTarget::Acceleration {
                acceleration: accel,
                yaw_accel,
            },
            Command::ThrustTorque { .. } => unreachable!("handled above"),
        };
        self.motion.target = Some(target);
        self.smoother.aim(&mut self.motion.smoother, &target);
    }

    /// The accel command's smoother target: the commanded acceleration, reduced near the speed
    /// limits so that the reference's speed settles at `max_speed` (`max_yaw_rate`):
    /// `clamp(u, −ω (v_max + v_r), ω (v_max − v_r))` per component.
    fn governed_acceleration(&self, accel: &Vector3<f64>, yaw_accel: f64) -> SmootherTarget {
        let reference = self.motion.smoother.reference();
        let c = &self.params.controller;
        let (w, v_max) = (c.smoother_bandwidth, self.limits.max_speed);
        let acceleration = Vector3::from_fn(|i, _| {
            let v = reference.velocity[i];
            // max/min, not clamp: they cannot panic whatever the bounds.
            accel[i].max(-w * (v_max + v)).min(w * (v_max - v))
        });
        let (wy, r_max, r) = (
            c.yaw_smoother_bandwidth,
            self.limits.max_yaw_rate,
            reference.yaw_rate,
        );
        SmootherTarget::Acceleration {
            acceleration,
            yaw_accel: yaw_accel.max(-wy * (r_max + r)).min(wy * (r_max - r)),
        }
    }

    /// The physical state. Kinematic mode: position and velocity from q, q'; the attitude is
    /// level with heading θ and the body rate is `[0, 0, θ']`.
    pub fn state(&self) -> VehicleState {
        match self.mode {
            DynamicsMode::Full => self.motion.state,
            DynamicsMode::Kinematic => {
                let (q, r) = (&self.motion.configuration, &self.motion.configuration_rate);
                VehicleState {
                    position: Vector3::new(q[0], q[1], q[2]),
                    velocity: Vector3::new(r[0], r[1], r[2]),
                    attitude: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[3]),
                    body_rate: Vector3::new(0.0, 0.0, r[3]),
                }
            }
        }
    }

    /// World-frame velocity, m/s (the same as `state().velocity`, without building the state).
    pub fn velocity(&self) -> Vector3<f64> {
        match self.mode {
            DynamicsMode::Full => self.motion.state.velocity,
            DynamicsMode::Kinematic => {
                let r = &self.motion.configuration_rate;
                Vector3::new(r[0], r[1], r[2])
            }
        }
    }

    /// q = [x, y, z, θ] with θ wrapped to (−π, π].
    pub fn configuration(&self) -> [f64; 4] {
        match self.mode {
            DynamicsMode::Full => {
                let p = &self.motion.state.position;
                [p.x, p.y, p.z, self.motion.state.yaw()]
            }
            DynamicsMode::Kinematic => {
                let q = &self.motion.configuration;
                [q[0], q[1], q[2], wrap_angle(q[3])]
            }
        }
    }

    /// q' = [vx, vy, vz, θ'].
    pub fn configuration_rate(&self) -> [f64; 4] {
        match self.mode {
            DynamicsMode::Full => {
                let v = &self.motion.state.velocity;
                [v.x, v.y, v.z, self.motion.state.yaw_rate()]
            }
            DynamicsMode::Kinematic => self.motion.configuration_rate,
        }
    }

    /// The smoothed reference the controller is tracking (Full mode, tracked commands only).
    pub fn reference(&self) -> Option<Reference> {
        match (self.mode, self.motion.target) {
            (DynamicsMode::Full, Some(_)) => Some(self.motion.smoother.reference()),
            _ => None,
        }
    }

    /// The command in force (after clamping to the limits).
    pub fn command(&self) -> Command {
        self.motion.command
    }

    /// The thrust (N) and torque (N·m) applied during the last sub-step, without noise. Full
    /// mode: the controller's saturated output (or the raw command). Kinematic mode: what a
    /// quadrotor would need for eq. (2)'s u, `M ‖u_xyz + g e3‖` and `[0, 0, Jzz u_θ]`.
    pub fn last_thrust_torque(&self) -> (f64, Vector3<f64>) {
        (
            self.motion.last_applied.thrust,
            self.motion.last_applied.torque,
        )
    }

    /// The physics sub-step (s).
    pub fn physics_dt(&self) -> f64 {
        self.physics_dt
    }

    /// The airframe.
    pub fn params(&self) -> &AirframeParams {
        &self.params
    }

    /// The command limits.
    pub fn limits(&self) -> &CommandLimits {
        &self.limits
    }

    /// The dynamics mode.
    pub fn mode(&self) -> DynamicsMode {
        self.mode
    }

    /// The vehicle's evolving state (see [`VehicleMotion`]).
    pub fn motion(&self) -> VehicleMotion {
        self.motion.clone()
    }

    /// Continues from `motion` (from [`motion`](Self::motion) of a vehicle of the same build):
    /// bit-identically the vehicle it was taken from. Errors, with nothing changed:
    /// [`Error::Snapshot`] for a non-finite number or a command this vehicle's mode cannot hold.
    pub fn set_motion(&mut self, motion: &VehicleMotion) -> Result<()> {
        motion.check_restorable(self.mode)?;
        self.motion = motion.clone();
        Ok(())
    }
}
