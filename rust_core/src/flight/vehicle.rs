//! One UAV: the command it holds, and the model that advances it (docs/task.md, docs/environments.md).
use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::airframe::AirframeParams;
use super::command::{Command, CommandKind, CommandLimits, DynamicsMode};
use super::geometric_controller::{GeometricController, ThrustTorque};
use super::planning_model::planning_model_step;
use super::reference_smoother::{Reference, ReferenceSmoother, SmootherState, SmootherTarget};
use super::rigid_body::{wrap_angle, RigidBody, VehicleState};
use crate::{Error, Result};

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
/// **Kinematic** mode: eq. (2) ([`planning_model_step`]) advanced every sub-step with
/// `u` chosen by command kind, then clamped per component to `±max_accel` (`±max_yaw_accel`
/// for θ) and so that the speed stays within `max_speed` (`max_yaw_rate`):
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
    params: AirframeParams,
    limits: CommandLimits,
    mode: DynamicsMode,
    physics_dt: f64,
    body: RigidBody,
    controller: GeometricController,
    smoother: ReferenceSmoother,
    /// Full mode: the rigid body's state.
    state: VehicleState,
    /// Kinematic mode: q and q' (θ unwrapped).
    configuration: [f64; 4],
    configuration_rate: [f64; 4],
    /// The command in force, clamped to the limits.
    command: Command,
    /// Full mode: the smoother's target for the command in force; `None` for thrust_torque.
    target: Option<SmootherTarget>,
    /// Kinematic mode, waypoint commands: the goal configuration (θ unwrapped).
    goal: [f64; 4],
    last_applied: ThrustTorque,
    /// Set when a sub-step diverged (see [`diverged`](Self::diverged)); cleared by a reset.
    diverged: bool,
}

/// Largest physics sub-step accepted, s.
pub const MAX_PHYSICS_DT: f64 = 1.0;
/// Largest `physics_dt × fastest rate` accepted (see [`AirframeParams::fastest_rate`]): the
/// explicit integration of a loop of rate ω is stable and accurate only for ω·dt well below 1.
pub const MAX_RATE_TIMES_DT: f64 = 0.5;

/// Checks `physics_dt` for a vehicle of `params` in `mode`: finite, in (0, [`MAX_PHYSICS_DT`]],
/// and fine enough for the airframe's fastest loop (`physics_dt × fastest_rate ≤`
/// [`MAX_RATE_TIMES_DT`]). The error names `physics_dt`.
pub fn check_physics_dt(
    params: &AirframeParams,
    mode: DynamicsMode,
    physics_dt: f64,
) -> Result<()> {
    if !(physics_dt.is_finite() && physics_dt > 0.0 && physics_dt <= MAX_PHYSICS_DT) {
        return Err(Error::param(
            "physics_dt",
            format!("must be finite, > 0 and <= {MAX_PHYSICS_DT} s, got {physics_dt}"),
        ));
    }
    let fastest = params.fastest_rate(mode);
    if physics_dt * fastest > MAX_RATE_TIMES_DT {
        return Err(Error::param(
            "physics_dt",
            format!(
                "{physics_dt} s is too coarse for this airframe's controller: physics_dt x its \
                 fastest rate ({fastest:.4} 1/s) must be <= {MAX_RATE_TIMES_DT}"
            ),
        ));
    }
    Ok(())
}

/// Speed beyond which a vehicle counts as diverged, m/s (no airframe of this engine flies
/// near it; a numerically unstable integration passes it within a few sub-steps).
pub const DIVERGENCE_SPEED: f64 = 1.0e3;
/// Distance from the origin beyond which a vehicle counts as diverged, m.
pub const DIVERGENCE_DISTANCE: f64 = 1.0e7;

/// The evolving part of a [`Vehicle`] (what a snapshot keeps): its state, the command in force
/// and the smoother's filters. Parameters, limits, mode and the derived controller and filter
/// matrices are not part of it: they come from the vehicle it is restored into.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VehicleMotion {
    state: VehicleState,
    configuration: [f64; 4],
    configuration_rate: [f64; 4],
    command: Command,
    target: Option<SmootherTarget>,
    goal: [f64; 4],
    last_applied: ThrustTorque,
    smoother: SmootherState,
    diverged: bool,
}

fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

#[cfg(test)]
impl VehicleMotion {
    /// The rigid-body state, for tests that forge snapshots.
    pub(crate) fn state_mut(&mut self) -> &mut VehicleState {
        &mut self.state
    }
}

/// `limits.max_thrust` / `limits.max_torque` at most the airframe's (see
/// [`CommandLimits::for_airframe`]); the error names the field. Scenario validation runs the same
/// check, so a scenario that validates builds its vehicles.
pub fn check_actuator_limits(params: &AirframeParams, limits: &CommandLimits) -> Result<()> {
    let actuator_limits = [
        ("max_thrust", limits.max_thrust, params.max_thrust, "N"),
        ("max_torque", limits.max_torque, params.max_torque, "N·m"),
    ];
    for (name, commanded, airframe, unit) in actuator_limits {
        if commanded > airframe {
            return Err(Error::param(
                format!("limits.{name}"),
                format!(
                    "{commanded} {unit} exceeds the airframe's {name} {airframe} {unit} \
                     (use CommandLimits::for_airframe)"
                ),
            ));
        }
    }
    Ok(())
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
            params,
            limits,
            mode,
            physics_dt,
            diverged: false,
        };
        vehicle.reset(Vector3::zeros(), 0.0);
        Ok(vehicle)
    }

    /// Puts the vehicle at rest at `position` with heading `yaw` (level in Full mode, q' = 0 in
    /// Kinematic mode), holding that pose.
    pub fn reset(&mut self, position: Vector3<f64>, yaw: f64) {
        let yaw = wrap_angle(yaw);
        self.diverged = false;
        self.state = VehicleState::at_rest(position, yaw);
        self.configuration = [position.x, position.y, position.z, yaw];
        self.configuration_rate = [0.0; 4];
        self.smoother.reset(position, Vector3::zeros(), yaw, 0.0);
        self.target = None;
        self.last_applied = ThrustTorque {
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
        self.diverged = false;
        self.state = state;
        let (p, v) = (state.position, state.velocity);
        self.configuration = [p.x, p.y, p.z, state.yaw()];
        self.configuration_rate = [v.x, v.y, v.z, state.body_rate.z];
        self.target = None;
        self.set_command(Command::zero(CommandKind::Waypoint))
    }

    /// The vehicle's evolving state (see [`VehicleMotion`]).
    pub fn motion(&self) -> VehicleMotion {
        VehicleMotion {
            state: self.state,
            configuration: self.configuration,
            configuration_rate: self.configuration_rate,
            command: self.command,
            target: self.target,
            goal: self.goal,
            last_applied: self.last_applied,
            smoother: self.smoother.chain_state(),
            diverged: self.diverged,
        }
    }

    /// Continues from `motion` (from [`motion`](Self::motion) of a vehicle of the same build):
    /// bit-identically the vehicle it was taken from. Errors, with nothing changed:
    /// [`Error::Snapshot`] for a non-finite number or a command this vehicle's mode cannot hold.
    pub fn set_motion(&mut self, motion: &VehicleMotion) -> Result<()> {
        let m = motion;
        let s = &m.state;
        let target = m.target.map(|t| match t {
            SmootherTarget::Position { position, yaw } => (position, yaw),
            SmootherTarget::Velocity { velocity, yaw_rate } => (velocity, yaw_rate),
            SmootherTarget::Acceleration {
                acceleration,
                yaw_accel,
            } => (acceleration, yaw_accel),
        });
        let command = m.command.components();
        let numbers = s
            .position
            .iter()
            .chain(s.velocity.iter())
            .chain(s.attitude.quaternion().coords.iter())
            .chain(s.body_rate.iter())
            .chain(m.configuration.iter())
            .chain(m.configuration_rate.iter())
            .chain(m.goal.iter())
            .chain(command.iter())
            .chain(std::iter::once(&m.last_applied.thrust))
            .chain(m.last_applied.torque.iter())
            .copied()
            .chain(target.into_iter().flat_map(|(v, x)| [v.x, v.y, v.z, x]))
            .chain(m.smoother.values());
        crate::snapshot::check_finite("vehicle state", numbers)?;
        let attitude = s.attitude.quaternion().coords;
        crate::snapshot::check_unit("vehicle attitude", attitude.iter().copied())?;
        if s.velocity.norm() > DIVERGENCE_SPEED || s.position.norm() > DIVERGENCE_DISTANCE {
            return Err(Error::Snapshot(format!(
                "vehicle state beyond the divergence limits ({DIVERGENCE_SPEED} m/s, \
                 {DIVERGENCE_DISTANCE} m)"
            )));
        }
        if self.mode == DynamicsMode::Kinematic && m.command.kind() == CommandKind::ThrustTorque {
            return Err(Error::Snapshot(
                "a kinematic vehicle cannot hold a thrust_torque command".into(),
            ));
        }
        self.state = m.state;
        self.configuration = m.configuration;
        self.configuration_rate = m.configuration_rate;
        self.command = m.command;
        self.target = m.target;
        self.goal = m.goal;
        self.last_applied = m.last_applied;
        self.smoother.set_chain_state(&m.smoother);
        self.diverged = m.diverged;
        Ok(())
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
        self.command = command;
        match self.mode {
            DynamicsMode::Full => self.set_full_target(&command),
            DynamicsMode::Kinematic => {
                if let Command::Waypoint { offset, yaw_offset } = command {
                    let q = &self.configuration;
                    self.goal = [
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
            self.target = None;
            return;
        }
        if self.target.is_none() {
            // Engaging the controller (after reset or raw thrust/torque): start the reference
            // where the vehicle is, so that nothing jumps.
            self.smoother.reset(
                self.state.position,
                self.state.velocity,
                self.state.yaw(),
                self.state.yaw_rate(),
            );
        }
        let target = match *command {
            Command::Waypoint { offset, yaw_offset } => {
                let reference_yaw = self.smoother.reference().yaw;
                let goal_yaw = wrap_angle(self.state.yaw() + yaw_offset);
                SmootherTarget::Position {
                    position: self.state.position + offset,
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
        self.target = Some(target);
        self.smoother.aim(&target);
    }

    /// The accel command's smoother target: the commanded acceleration, reduced near the speed
    /// limits so that the reference's speed settles at `max_speed` (`max_yaw_rate`):
    /// `clamp(u, −ω (v_max + v_r), ω (v_max − v_r))` per component.
    fn governed_acceleration(&self, accel: &Vector3<f64>, yaw_accel: f64) -> SmootherTarget {
        let reference = self.smoother.reference();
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

    /// Advances the vehicle by one physics sub-step (see the type's doc for each mode). `rng`
    /// is drawn from only when process noise is on.
    ///
    /// The divergence rule: the body rate is bounded by the airframe's `max_body_rate` (its norm
    /// scaled down), the kinematic yaw is kept wrapped to (−π, π], and a sub-step that leaves a
    /// non-finite state, a speed above [`DIVERGENCE_SPEED`] or a distance above
    /// [`DIVERGENCE_DISTANCE`] is undone: the vehicle stays at its last sound state, at rest, and
    /// [`diverged`](Self::diverged) is set (the world then disables the UAV with its own
    /// collision kind). A diverged vehicle no longer moves until it is reset.
    pub fn substep<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        if self.diverged {
            return;
        }
        let (state, configuration) = (self.state, self.configuration);
        match self.mode {
            DynamicsMode::Full => self.substep_full(rng),
            DynamicsMode::Kinematic => self.substep_kinematic(rng),
        }
        if !self.is_sound() {
            self.state = VehicleState {
                velocity: Vector3::zeros(),
                body_rate: Vector3::zeros(),
                ..state
            };
            self.configuration = configuration;
            self.configuration_rate = [0.0; 4];
            self.last_applied = ThrustTorque {
                thrust: 0.0,
                torque: Vector3::zeros(),
            };
            self.diverged = true;
        }
    }

    /// Whether the state after a sub-step is finite and within the divergence bounds.
    fn is_sound(&self) -> bool {
        let (position, velocity) = match self.mode {
            DynamicsMode::Full => {
                let s = &self.state;
                let q = s.attitude.quaternion();
                if !(s.body_rate.iter().all(|x| x.is_finite())
                    && q.coords.iter().all(|x| x.is_finite()))
                {
                    return false;
                }
                (s.position, s.velocity)
            }
            DynamicsMode::Kinematic => {
                let (q, r) = (&self.configuration, &self.configuration_rate);
                if !(q[3].is_finite() && r[3].is_finite()) {
                    return false;
                }
                (
                    Vector3::new(q[0], q[1], q[2]),
                    Vector3::new(r[0], r[1], r[2]),
                )
            }
        };
        let (thrust, torque) = (self.last_applied.thrust, self.last_applied.torque);
        position
            .iter()
            .chain(velocity.iter())
            .all(|x| x.is_finite())
            && thrust.is_finite()
            && torque.iter().all(|x| x.is_finite())
            && velocity.norm() <= DIVERGENCE_SPEED
            && position.norm() <= DIVERGENCE_DISTANCE
    }

    /// Whether a sub-step diverged since the last reset (see [`substep`](Self::substep)).
    pub fn diverged(&self) -> bool {
        self.diverged
    }

    fn substep_full<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let applied = match (self.target, self.command) {
            (Some(target), command) => {
                let target = match command {
                    Command::Accel { accel, yaw_accel } => {
                        let governed = self.governed_acceleration(&accel, yaw_accel);
                        self.smoother.aim(&governed);
                        governed
                    }
                    _ => target,
                };
                let out = self
                    .controller
                    .control(&self.state, &self.smoother.reference());
                self.smoother.advance(&target);
                out
            }
            (None, Command::ThrustTorque { thrust, torque }) => ThrustTorque { thrust, torque },
            (None, _) => unreachable!("every tracked command has a target"),
        };
        let noise = &self.params.process_noise;
        let mut force_noise = Vector3::zeros();
        let mut torque = applied.torque;
        if noise.force_std > 0.0 {
            force_noise = Vector3::from_fn(|_, _| standard_normal(rng)) * noise.force_std;
        }
        if noise.torque_std > 0.0 {
            torque += Vector3::from_fn(|_, _| standard_normal(rng)) * noise.torque_std;
        }
        self.state = self.body.step(
            &self.state,
            applied.thrust,
            &torque,
            &force_noise,
            self.physics_dt,
        );
        let rate = self.state.body_rate.norm();
        if rate > self.params.max_body_rate {
            self.state.body_rate *= self.params.max_body_rate / rate;
        }
        self.last_applied = applied;
    }

    fn substep_kinematic<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let dt = self.physics_dt;
        let (q, rate) = (self.configuration, self.configuration_rate);
        let c = &self.params.controller;
        let mut u = match self.command {
            Command::Accel { accel, yaw_accel } => [accel.x, accel.y, accel.z, yaw_accel],
            Command::Velocity { velocity, yaw_rate } => {
                let wanted = [velocity.x, velocity.y, velocity.z, yaw_rate];
                std::array::from_fn(|i| (wanted[i] - rate[i]) / dt)
            }
            Command::Waypoint { .. } => std::array::from_fn(|i| {
                let w = if i < 3 {
                    c.smoother_bandwidth
                } else {
                    c.yaw_smoother_bandwidth
                };
                w * w * (self.goal[i] - q[i]) - 2.0 * w * rate[i]
            }),
            Command::ThrustTorque { .. } => unreachable!("rejected by set_command"),
        };
        let l = &self.limits;
        for (i, ui) in u.iter_mut().enumerate() {
            let (a_max, v_max) = if i < 3 {
                (l.max_accel, l.max_speed)
            } else {
                (l.max_yaw_accel, l.max_yaw_rate)
            };
            let within_speed = ui.max((-v_max - rate[i]) / dt).min((v_max - rate[i]) / dt);
            *ui = within_speed.max(-a_max).min(a_max);
        }
        let noise = &self.params.process_noise;
        let mut nu = [0.0; 4];
        let mut omega = [0.0; 4];
        for i in 0..4 {
            let (position_std, rate_std) = if i < 3 {
                (noise.position_std, noise.velocity_std)
            } else {
                (noise.yaw_std, noise.yaw_rate_std)
            };
            if position_std > 0.0 {
                nu[i] = standard_normal(rng) * position_std;
            }
            if rate_std > 0.0 {
                omega[i] = standard_normal(rng) * rate_std;
            }
        }
        let (mut next_q, next_rate) = planning_model_step(&q, &rate, &u, dt, &nu, &omega);
        // θ kept wrapped (a long yaw-rate command would otherwise lose precision); the waypoint
        // goal moves by the same whole turns so that the waypoint law is unchanged.
        let wrapped = wrap_angle(next_q[3]);
        if wrapped.is_finite() {
            self.goal[3] += wrapped - next_q[3];
            next_q[3] = wrapped;
        }
        self.configuration = next_q;
        self.configuration_rate = next_rate;
        let p = &self.params;
        let thrust_vector = Vector3::new(u[0], u[1], u[2] + p.gravity) * p.mass;
        self.last_applied = ThrustTorque {
            thrust: thrust_vector.norm(),
            torque: Vector3::new(0.0, 0.0, p.inertia[2] * u[3]),
        };
    }

    /// The physical state. Kinematic mode: position and velocity from q, q'; the attitude is
    /// level with heading θ and the body rate is `[0, 0, θ']`.
    pub fn state(&self) -> VehicleState {
        match self.mode {
            DynamicsMode::Full => self.state,
            DynamicsMode::Kinematic => {
                let (q, r) = (&self.configuration, &self.configuration_rate);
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
            DynamicsMode::Full => self.state.velocity,
            DynamicsMode::Kinematic => {
                let r = &self.configuration_rate;
                Vector3::new(r[0], r[1], r[2])
            }
        }
    }

    /// q = [x, y, z, θ] with θ wrapped to (−π, π].
    pub fn configuration(&self) -> [f64; 4] {
        match self.mode {
            DynamicsMode::Full => {
                let p = &self.state.position;
                [p.x, p.y, p.z, self.state.yaw()]
            }
            DynamicsMode::Kinematic => {
                let q = &self.configuration;
                [q[0], q[1], q[2], wrap_angle(q[3])]
            }
        }
    }

    /// q' = [vx, vy, vz, θ'].
    pub fn configuration_rate(&self) -> [f64; 4] {
        match self.mode {
            DynamicsMode::Full => {
                let v = &self.state.velocity;
                [v.x, v.y, v.z, self.state.yaw_rate()]
            }
            DynamicsMode::Kinematic => self.configuration_rate,
        }
    }

    /// The smoothed reference the controller is tracking (Full mode, tracked commands only).
    pub fn reference(&self) -> Option<Reference> {
        match (self.mode, self.target) {
            (DynamicsMode::Full, Some(_)) => Some(self.smoother.reference()),
            _ => None,
        }
    }

    /// The command in force (after clamping to the limits).
    pub fn command(&self) -> Command {
        self.command
    }

    /// The thrust (N) and torque (N·m) applied during the last sub-step, without noise. Full
    /// mode: the controller's saturated output (or the raw command). Kinematic mode: what a
    /// quadrotor would need for eq. (2)'s u, `M ‖u_xyz + g e3‖` and `[0, 0, Jzz u_θ]`.
    pub fn last_thrust_torque(&self) -> (f64, Vector3<f64>) {
        (self.last_applied.thrust, self.last_applied.torque)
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
}
