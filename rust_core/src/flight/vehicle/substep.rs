//! One physics sub-step of a vehicle, in either dynamics mode, with the divergence rule.
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::Vehicle;
use crate::flight::{
    planning_model_step, wrap_angle, Command, DynamicsMode, ThrustTorque, VehicleState,
    DIVERGENCE_DISTANCE, DIVERGENCE_SPEED,
};

fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

impl Vehicle {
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
        if self.motion.diverged {
            return;
        }
        let (state, configuration) = (self.motion.state, self.motion.configuration);
        match self.mode {
            DynamicsMode::Full => self.substep_full(rng),
            DynamicsMode::Kinematic => self.substep_kinematic(rng),
        }
        if !self.is_sound() {
            self.motion.state = VehicleState {
                velocity: Vector3::zeros(),
                body_rate: Vector3::zeros(),
                ..state
            };
            self.motion.configuration = configuration;
            self.motion.configuration_rate = [0.0; 4];
            self.motion.last_applied = ThrustTorque {
                thrust: 0.0,
                torque: Vector3::zeros(),
            };
            self.motion.diverged = true;
        }
    }

    /// Whether the state after a sub-step is finite and within the divergence bounds.
    fn is_sound(&self) -> bool {
        let (position, velocity) = match self.mode {
            DynamicsMode::Full => {
                let s = &self.motion.state;
                let q = s.attitude.quaternion();
                if !(s.body_rate.iter().all(|x| x.is_finite())
                    && q.coords.iter().all(|x| x.is_finite()))
                {
                    return false;
                }
                (s.position, s.velocity)
            }
            DynamicsMode::Kinematic => {
                let (q, r) = (&self.motion.configuration, &self.motion.configuration_rate);
                if !(q[3].is_finite() && r[3].is_finite()) {
                    return false;
                }
                (
                    Vector3::new(q[0], q[1], q[2]),
                    Vector3::new(r[0], r[1], r[2]),
                )
            }
        };
        let (thrust, torque) = (
            self.motion.last_applied.thrust,
            self.motion.last_applied.torque,
        );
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
        self.motion.diverged
    }

    fn substep_full<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let applied = match (self.motion.target, self.motion.command) {
            (Some(target), command) => {
                let target = match command {
                    Command::Accel { accel, yaw_accel } => {
                        let governed = self.governed_acceleration(&accel, yaw_accel);
                        self.smoother.aim(&mut self.motion.smoother, &governed);
                        governed
                    }
                    _ => target,
                };
                let out = self
                    .controller
                    .control(&self.motion.state, &self.motion.smoother.reference());
                self.smoother.advance(&mut self.motion.smoother, &target);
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
        self.motion.state = self.body.step(
            &self.motion.state,
            applied.thrust,
            &torque,
            &force_noise,
            self.physics_dt,
        );
        let rate = self.motion.state.body_rate.norm();
        if rate > self.params.max_body_rate {
            self.motion.state.body_rate *= self.params.max_body_rate / rate;
        }
        self.motion.last_applied = applied;
    }

    fn substep_kinematic<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let dt = self.physics_dt;
        let (q, rate) = (self.motion.configuration, self.motion.configuration_rate);
        let c = &self.params.controller;
        let mut u = match self.motion.command {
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
                w * w * (self.motion.goal[i] - q[i]) - 2.0 * w * rate[i]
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
            self.motion.goal[3] += wrapped - next_q[3];
            next_q[3] = wrapped;
        }
        self.motion.configuration = next_q;
        self.motion.configuration_rate = next_rate;
        let p = &self.params;
        let thrust_vector = Vector3::new(u[0], u[1], u[2] + p.gravity) * p.mass;
        self.motion.last_applied = ThrustTorque {
            thrust: thrust_vector.norm(),
            torque: Vector3::new(0.0, 0.0, p.inertia[2] * u[3]),
        };
    }
}
