//! The quadrotor rigid body of eq. (1) and its integrator.
//!
//! The paper writes eq. (1) with e3 pointing **down**: `M p'' = −u_f R e3 + M g e3`. This
//! engine's world frame is z **up** (docs/task.md), so with the body z axis along the thrust the
//! same physics reads
//!
//! ```text
//! M p'' = u_f R e3 − M g e3,    R' = R S(w),    J w' = S(J w) w + u_τ
//! ```
//!
//! (`S(J w) w = (J w) × w = −w × J w`, the gyroscopic term of Euler's equations).
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// The state of eq. (1): position, velocity (world frame, z up), attitude R (body → world) as
/// a unit quaternion, and body angular rate w.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VehicleState {
    /// Position of the centre of mass p (m).
    pub position: Vector3<f64>,
    /// Velocity p' (m/s).
    pub velocity: Vector3<f64>,
    /// Attitude R ∈ SO(3), rotating body vectors into the world frame.
    pub attitude: UnitQuaternion<f64>,
    /// Angular rate w in the body frame (rad/s).
    pub body_rate: Vector3<f64>,
}

impl VehicleState {
    /// At rest at `position`, level, heading `yaw` (rad).
    pub fn at_rest(position: Vector3<f64>, yaw: f64) -> Self {
        VehicleState {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            body_rate: Vector3::zeros(),
        }
    }

    /// Heading θ: the angle of the body x axis projected on the horizontal plane, in (−π, π].
    pub fn yaw(&self) -> f64 {
        let r = self.attitude.to_rotation_matrix();
        wrap_angle(r[(1, 0)].atan2(r[(0, 0)]))
    }

    /// θ' = d/dt atan2(R21, R11) with R' = R S(w) (exact, valid whenever the body x axis is not
    /// vertical).
    pub fn yaw_rate(&self) -> f64 {
        let r = *self.attitude.to_rotation_matrix().matrix();
        let r_dot = r * hat(&self.body_rate);
        let (c, s) = (r[(0, 0)], r[(1, 0)]);
        let denominator = c * c + s * s;
        if denominator < 1e-12 {
            return 0.0;
        }
        (c * r_dot[(1, 0)] - s * r_dot[(0, 0)]) / denominator
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = angle - TAU * ((angle + PI) / TAU).floor();
    // `wrapped` is in [−π, π); move the closed end to +π.
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// The hat map S(x) of eq. (1): `S(x) y = x × y`.
pub fn hat(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// The inverse of [`hat`] on the skew-symmetric part of `m`.
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

/// Constant parameters of eq. (1) needed by the integrator (precomputed from the airframe).
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    mass: f64,
    gravity: f64,
    inertia: Matrix3<f64>,
    inertia_inverse: Matrix3<f64>,
}

/// The time derivative of a state, with the quaternion's derivative as a raw quaternion.
#[derive(Debug, Clone, Copy)]
struct Derivative {
    velocity: Vector3<f64>,
    acceleration: Vector3<f64>,
    attitude: Quaternion<f64>,
    angular_acceleration: Vector3<f64>,
}

/// An unnormalised state inside a Runge–Kutta step.
#[derive(Debug, Clone, Copy)]
struct Stage {
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    attitude: Quaternion<f64>,
    body_rate: Vector3<f64>,
}

impl RigidBody {
    /// `inertia` must be symmetric positive definite (checked by `AirframeParams::validate`).
    pub fn new(mass: f64, gravity: f64, inertia: Matrix3<f64>) -> Self {
        let inertia_inverse = inertia.try_inverse().unwrap_or_else(Matrix3::identity);
        RigidBody {
            mass,
            gravity,
            inertia,
            inertia_inverse,
        }
    }

    /// The inertia matrix J (kg·m²).
    pub fn inertia(&self) -> &Matrix3<f64> {
        &self.inertia
    }

    /// eq. (1), z-up form: the derivative of `(p, v, q, w)` under thrust `thrust` (N, along the
    /// body z axis), body torque `torque` (N·m) and an additive world-frame force
    /// `disturbance` (N). The quaternion obeys `q' = ½ q ⊗ (0, w)`, which is `R' = R S(w)`.
    fn equations_of_motion(
        &self,
        state: &Stage,
        thrust: f64,
        torque: &Vector3<f64>,
        disturbance: &Vector3<f64>,
    ) -> Derivative {
        let q = &state.attitude;
        // Third column of R(q) for a possibly slightly unnormalised q, divided by |q|².
        let norm_sq = q.norm_squared();
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        let body_z = Vector3::new(
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            w * w - x * x - y * y + z * z,
        ) / norm_sq;
        let acceleration = body_z * (thrust / self.mass) + disturbance / self.mass
            - Vector3::new(0.0, 0.0, self.gravity);
        let rate = &state.body_rate;
        let attitude = q * Quaternion::from_parts(0.0, *rate) * 0.5;
        let momentum = self.inertia * rate;
        let angular_acceleration = self.inertia_inverse * (momentum.cross(rate) + torque);
        Derivative {
            velocity: state.velocity,
            acceleration,
            attitude,
            angular_acceleration,
        }
    }

    /// Advances `state` by `dt` with the classical 4th-order Runge–Kutta scheme, the inputs
    /// held constant over the step, then renormalises the quaternion so that the attitude
    /// stays on SO(3) (its rotation matrix is orthonormal to rounding, whatever the number of
    /// steps). RK4 integrates constant acceleration exactly, so free fall is exact.
    pub fn step(
        &self,
        state: &VehicleState,
        thrust: f64,
        torque: &Vector3<f64>,
        disturbance: &Vector3<f64>,
        dt: f64,
    ) -> VehicleState {
        let start = Stage {
            position: state.position,
            velocity: state.velocity,
            attitude: *state.attitude.quaternion(),
            body_rate: state.body_rate,
        };
        let advance = |d: &Derivative, h: f64| Stage {
            position: start.position + d.velocity * h,
            velocity: start.velocity + d.acceleration * h,
            attitude: start.attitude + d.attitude * h,
            body_rate: start.body_rate + d.angular_acceleration * h,
        };
        let f = |s: &Stage| self.equations_of_motion(s, thrust, torque, disturbance);
        let k1 = f(&start);
        let k2 = f(&advance(&k1, 0.5 * dt));
        let k3 = f(&advance(&k2, 0.5 * dt));
        let k4 = f(&advance(&k3, dt));
        let sixth = dt / 6.0;
        let combine3 = |a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>, d: Vector3<f64>| {
            (a + (b + c) * 2.0 + d) * sixth
        };
        let attitude = start.attitude
            + (k1.attitude + (k2.attitude + k3.attitude) * 2.0 + k4.attitude) * sixth;
        VehicleState {
            position: start.position + combine3(k1.velocity, k2.velocity, k3.velocity, k4.velocity),
            velocity: start.velocity
                + combine3(
                    k1.acceleration,
                    k2.acceleration,
                    k3.acceleration,
                    k4.acceleration,
                ),
            attitude: UnitQuaternion::new_normalize(attitude),
            body_rate: start.body_rate
                + combine3(
                    k1.angular_acceleration,
                    k2.angular_acceleration,
                    k3.angular_acceleration,
                    k4.angular_acceleration,
                ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-15);
    }

    #[test]
    fn hat_is_the_cross_product_and_vee_inverts_it() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 1.1);
        assert!((hat(&a) * b - a.cross(&b)).norm() < 1e-15);
        assert!((vee(&hat(&a)) - a).norm() < 1e-15);
    }

    #[test]
    fn yaw_rate_matches_a_finite_difference_of_yaw() {
        let state = VehicleState {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
            body_rate: Vector3::new(0.4, -0.5, 0.9),
        };
        let h = 1e-6;
        let ahead = VehicleState {
            attitude: state.attitude * UnitQuaternion::from_scaled_axis(state.body_rate * h),
            ..state
        };
        let numeric = (ahead.yaw() - state.yaw()) / h;
        assert!(
            (numeric - state.yaw_rate()).abs() < 1e-5,
            "{numeric} vs {}",
            state.yaw_rate()
        );
    }
}
