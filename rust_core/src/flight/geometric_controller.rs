//! The geometric tracking controller on SE(3) of T. Lee, M. Leok and N. H. McClamroch,
//! "Geometric tracking control of a quadrotor UAV on SE(3)", IEEE CDC 2010, in this engine's
//! z-up frame (docs/task.md).
use nalgebra::{Matrix3, Rotation3, Vector3};

use super::airframe::AirframeParams;
use super::reference_smoother::Reference;
use super::rigid_body::{hat, vee, VehicleState};

/// Time step (s) of the central differences that turn the reference's derivatives into the
/// desired angular rate and acceleration (see [`GeometricController::desired_rates`]).
const FEEDFORWARD_STEP: f64 = 2e-4;

/// Collective thrust and body torque: the inputs of eq. (1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThrustTorque {
    /// u_f (N), in [0, f_max].
    pub thrust: f64,
    /// u_τ (N·m), with ‖u_τ‖ ≤ τ_max.
    pub torque: Vector3<f64>,
}

/// Lee–Leok–McClamroch tracking: position and velocity errors give the desired thrust vector;
/// its direction and the desired yaw give the desired attitude R_d; attitude and rate errors
/// on SO(3) plus the gyroscopic feed-forward give the moment. Both outputs are saturated to the
/// airframe's limits. The attitude loop is almost globally exponentially stable: it recovers
/// from any attitude error short of 180°.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricController {
    mass: f64,
    gravity: f64,
    inertia: Matrix3<f64>,
    max_thrust: f64,
    max_torque: f64,
    position_gain: f64,
    velocity_gain: f64,
    attitude_gain: f64,
    rate_gain: f64,
}

/// Saturates a torque to `‖τ‖ ≤ max_torque` giving roll and pitch priority over yaw: the
/// horizontal part is scaled into the bound first and yaw gets what remains. Keeping the thrust
/// axis under control matters more than the heading.
pub fn saturate_torque(torque: Vector3<f64>, max_torque: f64) -> Vector3<f64> {
    let horizontal = (torque.x * torque.x + torque.y * torque.y).sqrt();
    let scale = if horizontal > max_torque {
        max_torque / horizontal
    } else {
        1.0
    };
    let (tx, ty) = (torque.x * scale, torque.y * scale);
    let yaw_budget = (max_torque * max_torque - tx * tx - ty * ty)
        .max(0.0)
        .sqrt();
    Vector3::new(tx, ty, torque.z.max(-yaw_budget).min(yaw_budget))
}

/// The attitude whose body z axis is along `thrust_direction` (unit) and whose body x axis is
/// the heading `yaw` projected on the plane normal to it (Lee et al.'s construction with
/// b1_c = [cos θ, sin θ, 0]).
pub fn attitude_from_thrust_and_yaw(thrust_direction: &Vector3<f64>, yaw: f64) -> Matrix3<f64> {
    let (sin, cos) = yaw.sin_cos();
    attitude_from_thrust_and_heading(thrust_direction, cos, sin)
}

/// [`attitude_from_thrust_and_yaw`] with the heading given as `(cos θ, sin θ)`.
fn attitude_from_thrust_and_heading(b3: &Vector3<f64>, cos: f64, sin: f64) -> Matrix3<f64> {
    let heading = Vector3::new(cos, sin, 0.0);
    let b2 = b3.cross(&heading);
    let b2_norm = b2.norm();
    let b2 = if b2_norm > 1e-9 {
        b2 / b2_norm
    } else {
        // Thrust axis horizontal and along the heading: take the heading's left normal instead.
        let left = Vector3::new(-sin, cos, 0.0);
        (left - b3 * b3.dot(&left)).normalize()
    };
    let b1 = b2.cross(b3);
    Matrix3::from_columns(&[b1, b2, *b3])
}

/// `(cos, sin)` of `θ + δ` from those of θ, by the angle-addition formulas with a Taylor
/// series for the small δ of the feed-forward differences (one `sin_cos` saved per call).
fn rotate_heading(cos: f64, sin: f64, delta: f64) -> (f64, f64) {
    let (sin_d, cos_d) = if delta.abs() < 1e-2 {
        let d2 = delta * delta;
        (
            delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0)),
            1.0 - d2 / 2.0 * (1.0 - d2 / 12.0),
        )
    } else {
        delta.sin_cos()
    };
    (cos * cos_d - sin * sin_d, sin * cos_d + cos * sin_d)
}

impl GeometricController {
    /// Gains and limits from `params` (which must be valid).
    pub fn new(params: &AirframeParams) -> Self {
        let c = &params.controller;
        GeometricController {
            mass: params.mass,
            gravity: params.gravity,
            inertia: params.inertia_matrix(),
            max_thrust: params.max_thrust,
            max_torque: params.max_torque,
            position_gain: c.position_gain,
            velocity_gain: c.velocity_gain,
            attitude_gain: c.attitude_gain,
            rate_gain: c.rate_gain,
        }
    }

    /// The attitude that realises the reference acceleration `a_r + g e3` with yaw θ_r,
    /// extrapolated `h` seconds ahead with the reference's jerk, snap, yaw rate and yaw
    /// acceleration (Taylor series).
    /// `(cos, sin)` of the reference yaw are passed in, computed once per control step.
    fn reference_attitude(
        &self,
        reference: &Reference,
        cos: f64,
        sin: f64,
        h: f64,
    ) -> Matrix3<f64> {
        let thrust = reference.acceleration
            + reference.jerk * h
            + reference.snap * (0.5 * h * h)
            + Vector3::new(0.0, 0.0, self.gravity);
        let delta = reference.yaw_rate * h + 0.5 * reference.yaw_accel * h * h;
        let (cos, sin) = rotate_heading(cos, sin, delta);
        let norm = thrust.norm();
        let direction = if norm > 1e-9 {
            thrust / norm
        } else {
            Vector3::z()
        };
        attitude_from_thrust_and_heading(&direction, cos, sin)
    }

    /// Desired body rate Ω_d and its derivative Ω_d' (body frame of R_d) from the reference's
    /// derivatives (differential flatness): with R(t) the attitude that realises the reference,
    /// `S(Ω_d) = Rᵀ R'` and `S(Ω_d') = R'ᵀ R' + Rᵀ R''`, R' and R'' from central differences of
    /// the smooth R(t) over ±0.2 ms. The position feedback's own contribution to R_d' is left
    /// out, as usual for this controller's implementations; the attitude loop absorbs it.
    pub fn desired_rates(&self, reference: &Reference) -> (Vector3<f64>, Vector3<f64>) {
        let (sin, cos) = reference.yaw.sin_cos();
        self.desired_rates_with_heading(reference, cos, sin)
    }

    fn desired_rates_with_heading(
        &self,
        reference: &Reference,
        cos: f64,
        sin: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let h = FEEDFORWARD_STEP;
        let behind = self.reference_attitude(reference, cos, sin, -h);
        let now = self.reference_attitude(reference, cos, sin, 0.0);
        let ahead = self.reference_attitude(reference, cos, sin, h);
        let r_dot = (ahead - behind) / (2.0 * h);
        let r_ddot = (ahead - now * 2.0 + behind) / (h * h);
        let rate = vee(&(now.transpose() * r_dot));
        let rate_dot = vee(&(r_dot.transpose() * r_dot + now.transpose() * r_ddot));
        (rate, rate_dot)
    }

    /// The thrust and torque that track `reference` from `state` (z-up form of Lee et al.):
    ///
    /// ```text
    /// F   = M (−k_x e_x − k_v e_v + g e3 + a_r),       u_f = clamp(F · R e3, 0, f_max)
    /// R_d = [b2_d × b3_d, b2_d, b3_d],  b3_d = F/‖F‖, b2_d ∝ b3_d × [cos θ_r, sin θ_r, 0]
    /// e_R = ½ vee(R_dᵀ R − Rᵀ R_d),    e_Ω = Ω − Rᵀ R_d Ω_d
    /// u_τ = J(−k_R e_R − k_Ω e_Ω) + Ω × J Ω − J (S(Ω) Rᵀ R_d Ω_d − Rᵀ R_d Ω_d')
    /// ```
    ///
    /// with `k_x = M·position_gain`, `k_R = J·attitude_gain` etc.; `Ω × J Ω` cancels eq. (1)'s
    /// gyroscopic term `S(J w) w`. The torque is saturated by [`saturate_torque`].
    pub fn control(&self, state: &VehicleState, reference: &Reference) -> ThrustTorque {
        let position_error = state.position - reference.position;
        let velocity_error = state.velocity - reference.velocity;
        let force = (-position_error * self.position_gain - velocity_error * self.velocity_gain
            + reference.acceleration
            + Vector3::new(0.0, 0.0, self.gravity))
            * self.mass;
        let rotation: Rotation3<f64> = state.attitude.to_rotation_matrix();
        let r = rotation.matrix();
        let body_z = r.column(2).into_owned();
        let thrust = force.dot(&body_z).max(0.0).min(self.max_thrust);

        let force_norm = force.norm();
        let thrust_direction = if force_norm > 1e-12 {
            force / force_norm
        } else {
            Vector3::z()
        };
        let (sin, cos) = reference.yaw.sin_cos();
        let desired = attitude_from_thrust_and_heading(&thrust_direction, cos, sin);
        let (desired_rate, desired_rate_dot) = self.desired_rates_with_heading(reference, cos, sin);

        let relative = r.transpose() * desired; // Rᵀ R_d
        let attitude_error = vee(&(desired.transpose() * r - relative));
        let rate = state.body_rate;
        let rate_error = rate - relative * desired_rate;
        let feedback = -(attitude_error * self.attitude_gain + rate_error * self.rate_gain);
        let torque = self.inertia * feedback + rate.cross(&(self.inertia * rate))
            - self.inertia * (hat(&rate) * relative * desired_rate - relative * desired_rate_dot);
        ThrustTorque {
            thrust,
            torque: saturate_torque(torque, self.max_torque),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_at_the_reference_needs_exactly_the_weight() {
        let params = AirframeParams::default();
        let controller = GeometricController::new(&params);
        let state = VehicleState::at_rest(Vector3::new(1.0, 2.0, 3.0), 0.4);
        let out = controller.control(&state, &Reference::at_rest(state.position, 0.4));
        assert!((out.thrust - params.mass * params.gravity).abs() < 1e-15);
        assert!(out.torque.norm() < 1e-15);
    }

    #[test]
    fn desired_attitude_has_the_requested_axis_and_heading() {
        let direction = Vector3::new(0.3, -0.2, 1.0).normalize();
        let r = attitude_from_thrust_and_yaw(&direction, 0.7);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        assert!((r.column(2) - direction).norm() < 1e-15);
        // Body y is normal to the heading, so body x lies in the plane of b3 and the heading
        // and points forward.
        let heading = Vector3::new(0.7f64.cos(), 0.7f64.sin(), 0.0);
        assert!(r.column(1).dot(&heading).abs() < 1e-14);
        assert!(r.column(0).dot(&heading) > 0.9);
    }

    #[test]
    fn desired_rate_of_a_coordinated_yaw_turn_is_the_yaw_rate() {
        let params = AirframeParams::default();
        let controller = GeometricController::new(&params);
        let reference = Reference {
            yaw_rate: 0.8,
            ..Reference::at_rest(Vector3::zeros(), 0.3)
        };
        let (rate, rate_dot) = controller.desired_rates(&reference);
        assert!((rate - Vector3::new(0.0, 0.0, 0.8)).norm() < 1e-8, "{rate}");
        assert!(rate_dot.norm() < 1e-5, "{rate_dot}");
    }

    #[test]
    fn rotated_heading_matches_sin_cos() {
        for (yaw, delta) in [(0.3, 2e-3), (-2.0, -9e-3), (1.0, 0.5)] {
            let (s, c) = f64::sin_cos(yaw);
            let (c2, s2) = rotate_heading(c, s, delta);
            assert!((c2 - (yaw + delta).cos()).abs() < 1e-15);
            assert!((s2 - (yaw + delta).sin()).abs() < 1e-15);
        }
    }

    #[test]
    fn torque_priority_saturation_keeps_roll_pitch() {
        let t = saturate_torque(Vector3::new(0.006, 0.0, 0.01), 0.008);
        assert!((t.x - 0.006).abs() < 1e-15);
        assert!((t.norm() - 0.008).abs() < 1e-15);
        let t = saturate_torque(Vector3::new(0.03, 0.04, 1.0), 0.008);
        assert!((t - Vector3::new(0.0048, 0.0064, 0.0)).norm() < 1e-15);
    }
}
