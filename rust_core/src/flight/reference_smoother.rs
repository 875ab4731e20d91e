//! The reference smoother (docs/task.md): turns the stepwise high-level reference into a
//! trajectory with continuous derivatives for the geometric controller.
use nalgebra::{Matrix3, Matrix5, Vector2, Vector3, Vector4};

/// One sample of the smoothed reference: what the controller tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// p_r (m).
    pub position: Vector3<f64>,
    /// p_r' (m/s).
    pub velocity: Vector3<f64>,
    /// p_r'' (m/s²).
    pub acceleration: Vector3<f64>,
    /// p_r''' (m/s³).
    pub jerk: Vector3<f64>,
    /// p_r'''' (m/s⁴).
    pub snap: Vector3<f64>,
    /// θ_r (rad, unwrapped: continuous over turns).
    pub yaw: f64,
    /// θ_r' (rad/s).
    pub yaw_rate: f64,
    /// θ_r'' (rad/s²).
    pub yaw_accel: f64,
}

impl Reference {
    /// At rest at `position` with heading `yaw`.
    pub fn at_rest(position: Vector3<f64>, yaw: f64) -> Self {
        Reference {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            jerk: Vector3::zeros(),
            snap: Vector3::zeros(),
            yaw,
            yaw_rate: 0.0,
            yaw_accel: 0.0,
        }
    }
}

/// What the smoother converges to, per translational axis and for yaw.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum SmootherTarget {
    /// A position (m) and an unwrapped yaw (rad): 4th-order / 2nd-order filters.
    Position {
        /// m, world frame.
        position: Vector3<f64>,
        /// Unwrapped, rad.
        yaw: f64,
    },
    /// A velocity (m/s) and a yaw rate (rad/s): 3rd-order / 1st-order filters on the rates.
    Velocity {
        /// m/s, world frame.
        velocity: Vector3<f64>,
        /// rad/s.
        yaw_rate: f64,
    },
    /// An acceleration (m/s²) and a yaw acceleration (rad/s²): 2nd-order filter on the
    /// acceleration; the yaw acceleration is applied as is.
    Acceleration {
        /// m/s², world frame.
        acceleration: Vector3<f64>,
        /// rad/s².
        yaw_accel: f64,
    },
}

/// The exact zero-order-hold discretisation `x⁺ = Φ x + Γ r` of one linear filter, plus its
/// continuous-time last row (to report the highest derivative).
#[derive(Debug, Clone, PartialEq)]
struct Discretised<const N: usize> {
    transition: nalgebra::SMatrix<f64, N, N>,
    input: nalgebra::SVector<f64, N>,
    last_row: nalgebra::SVector<f64, N>,
    last_input: f64,
}

/// Critically damped filters (all poles at −ω): the position chain `[p, v, a, j]` is driven by
/// its snap, the yaw chain `[θ, θ']` by its acceleration. Each mode puts the poles at −ω on the
/// part of the chain it commands, so the output has no overshoot on steps, and the chain's state
/// is shared by the modes, so switching commands keeps p_r … j_r continuous.
///
/// For a position step Δ the smoothed reference peaks at |v| ≈ 0.224 ω Δ and |a| ≈ 0.13 ω² Δ,
/// and settles to 2 % of Δ after ≈ 8.4/ω. Ramps are followed with a lag of 4/ω (position),
/// 3/ω (velocity) and 2/ω (acceleration) seconds.
///
/// This type holds the discretised filters only; the chains they advance are a
/// [`SmootherState`] its owner keeps (a vehicle, in its [`VehicleMotion`](super::VehicleMotion)).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceSmoother {
    position_mode: Discretised<4>,
    velocity_mode: Discretised<4>,
    acceleration_mode: Discretised<4>,
    yaw_angle_mode: Discretised<2>,
    yaw_rate_mode: Discretised<2>,
    yaw_accel_mode: Discretised<2>,
}

/// The evolving part of a [`ReferenceSmoother`]: its filter chains and last outputs (the filters
/// themselves follow from the airframe, so a vehicle's snapshot keeps this part only).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SmootherState {
    /// Per axis `[p, v, a, j]`.
    chains: [Vector4<f64>; 3],
    /// `[θ, θ']`.
    yaw_chain: Vector2<f64>,
    /// The last row outputs (snap, yaw acceleration) for the current target.
    snap: Vector3<f64>,
    yaw_accel: f64,
}

impl SmootherState {
    /// The filters at `position`, `velocity`, heading `yaw` (unwrapped) and yaw rate, with zero
    /// acceleration and jerk.
    pub fn new(position: Vector3<f64>, velocity: Vector3<f64>, yaw: f64, yaw_rate: f64) -> Self {
        SmootherState {
            chains: std::array::from_fn(|axis| {
                Vector4::new(position[axis], velocity[axis], 0.0, 0.0)
            }),
            yaw_chain: Vector2::new(yaw, yaw_rate),
            snap: Vector3::zeros(),
            yaw_accel: 0.0,
        }
    }

    /// The current smoothed reference (snap and yaw acceleration are those of the last
    /// target given to [`ReferenceSmoother::advance`] or [`aim`](ReferenceSmoother::aim)).
    pub fn reference(&self) -> Reference {
        let component =
            |k: usize| Vector3::new(self.chains[0][k], self.chains[1][k], self.chains[2][k]);
        Reference {
            position: component(0),
            velocity: component(1),
            acceleration: component(2),
            jerk: component(3),
            snap: self.snap,
            yaw: self.yaw_chain[0],
            yaw_rate: self.yaw_chain[1],
            yaw_accel: self.yaw_accel,
        }
    }

    /// Every number of the state (for finiteness checks).
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.chains
            .iter()
            .flat_map(|c| c.iter())
            .chain(self.yaw_chain.iter())
            .chain(self.snap.iter())
            .chain(std::iter::once(&self.yaw_accel))
            .copied()
    }
}

/// Discretises `x' = A x + b r` exactly over `dt` (r held): the matrix exponential of the
/// augmented system `[[A, b], [0, 0]] dt`.
fn discretise_position(last_row: Vector4<f64>, last_input: f64, dt: f64) -> Discretised<4> {
    let mut augmented = Matrix5::zeros();
    for i in 0..3 {
        augmented[(i, i + 1)] = 1.0;
    }
    for j in 0..4 {
        augmented[(3, j)] = last_row[j];
    }
    augmented[(3, 4)] = last_input;
    let exp = (augmented * dt).exp();
    Discretised {
        transition: exp.fixed_view::<4, 4>(0, 0).into_owned(),
        input: exp.fixed_view::<4, 1>(0, 4).into_owned(),
        last_row,
        last_input,
    }
}

fn discretise_yaw(last_row: Vector2<f64>, last_input: f64, dt: f64) -> Discretised<2> {
    let augmented = Matrix3::new(
        0.0,
        1.0,
        0.0,
        last_row[0],
        last_row[1],
        last_input,
        0.0,
        0.0,
        0.0,
    );
    let exp = (augmented * dt).exp();
    Discretised {
        transition: exp.fixed_view::<2, 2>(0, 0).into_owned(),
        input: exp.fixed_view::<2, 1>(0, 2).into_owned(),
        last_row,
        last_input,
    }
}

impl ReferenceSmoother {
    /// Filters with bandwidths `bandwidth` (position) and `yaw_bandwidth` (rad/s), advanced in
    /// steps of `dt` (s). All three must be positive (checked by the vehicle).
    pub fn new(bandwidth: f64, yaw_bandwidth: f64, dt: f64) -> Self {
        let w = bandwidth;
        let (w2, w3, w4) = (w * w, w * w * w, w * w * w * w);
        // (s + ω)⁴ = s⁴ + 4ω s³ + 6ω² s² + 4ω³ s + ω⁴, and so on for the lower orders.
        let position_mode =
            discretise_position(Vector4::new(-w4, -4.0 * w3, -6.0 * w2, -4.0 * w), w4, dt);
        let velocity_mode =
            discretise_position(Vector4::new(0.0, -w3, -3.0 * w2, -3.0 * w), w3, dt);
        let acceleration_mode = discretise_position(Vector4::new(0.0, 0.0, -w2, -2.0 * w), w2, dt);
        let y = yaw_bandwidth;
        let yaw_angle_mode = discretise_yaw(Vector2::new(-y * y, -2.0 * y), y * y, dt);
        let yaw_rate_mode = discretise_yaw(Vector2::new(0.0, -y), y, dt);
        let yaw_accel_mode = discretise_yaw(Vector2::zeros(), 1.0, dt);
        ReferenceSmoother {
            position_mode,
            velocity_mode,
            acceleration_mode,
            yaw_angle_mode,
            yaw_rate_mode,
            yaw_accel_mode,
        }
    }

    /// Sets `state`'s highest derivatives for `target` at its current chains (so that
    /// [`SmootherState::reference`] reports the snap the filter is about to apply).
    pub fn aim(&self, state: &mut SmootherState, target: &SmootherTarget) {
        let (mode, yaw_mode, r, r_yaw) = self.modes(target);
        let snap = Vector3::from_fn(|axis, _| {
            mode.last_row.dot(&state.chains[axis]) + mode.last_input * r[axis]
        });
        let yaw_accel = yaw_mode.last_row.dot(&state.yaw_chain) + yaw_mode.last_input * r_yaw;
        state.snap = snap;
        state.yaw_accel = yaw_accel;
    }

    /// Advances `state` by one `dt` towards `target` (held over the step, exact solution).
    pub fn advance(&self, state: &mut SmootherState, target: &SmootherTarget) {
        let (mode, yaw_mode, r, r_yaw) = self.modes(target);
        let (transition, input) = (mode.transition, mode.input);
        let (yaw_transition, yaw_input) = (yaw_mode.transition, yaw_mode.input);
        for axis in 0..3 {
            state.chains[axis] = transition * state.chains[axis] + input * r[axis];
        }
        state.yaw_chain = yaw_transition * state.yaw_chain + yaw_input * r_yaw;
        self.aim(state, target);
    }

    fn modes(
        &self,
        target: &SmootherTarget,
    ) -> (&Discretised<4>, &Discretised<2>, Vector3<f64>, f64) {
        match *target {
            SmootherTarget::Position { position, yaw } => {
                (&self.position_mode, &self.yaw_angle_mode, position, yaw)
            }
            SmootherTarget::Velocity { velocity, yaw_rate } => {
                (&self.velocity_mode, &self.yaw_rate_mode, velocity, yaw_rate)
            }
            SmootherTarget::Acceleration {
                acceleration,
                yaw_accel,
            } => (
                &self.acceleration_mode,
                &self.yaw_accel_mode,
                acceleration,
                yaw_accel,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed form of the unit step response of ω⁴/(s+ω)⁴ from rest:
    /// 1 − e^{−ωt}(1 + ωt + (ωt)²/2 + (ωt)³/6).
    fn step_response(w: f64, t: f64) -> f64 {
        let x = w * t;
        1.0 - (-x).exp() * (1.0 + x + x * x / 2.0 + x * x * x / 6.0)
    }

    #[test]
    fn position_step_follows_the_closed_form_and_never_overshoots() {
        let (w, dt) = (4.0, 0.002);
        let smoother = ReferenceSmoother::new(w, 4.0, dt);
        let mut state = SmootherState::new(Vector3::zeros(), Vector3::zeros(), 0.0, 0.0);
        let target = SmootherTarget::Position {
            position: Vector3::new(1.0, -2.0, 0.5),
            yaw: 0.0,
        };
        for k in 1..=2000 {
            smoother.advance(&mut state, &target);
            let t = k as f64 * dt;
            let p = state.reference().position;
            assert!((p.x - step_response(w, t)).abs() < 1e-10, "t = {t}");
            assert!((p.y + 2.0 * step_response(w, t)).abs() < 1e-10);
            assert!(p.x <= 1.0 + 1e-12);
        }
    }

    #[test]
    fn velocity_mode_converges_to_the_commanded_rate() {
        let smoother = ReferenceSmoother::new(4.0, 4.0, 0.002);
        let mut state = SmootherState::new(Vector3::zeros(), Vector3::zeros(), 0.0, 0.0);
        let target = SmootherTarget::Velocity {
            velocity: Vector3::new(1.0, 0.0, -0.5),
            yaw_rate: 0.3,
        };
        for _ in 0..5000 {
            smoother.advance(&mut state, &target);
        }
        let r = state.reference();
        assert!((r.velocity - Vector3::new(1.0, 0.0, -0.5)).norm() < 1e-9);
        assert!((r.yaw_rate - 0.3).abs() < 1e-9);
        assert!(r.acceleration.norm() < 1e-9 && r.snap.norm() < 1e-8);
    }

    #[test]
    fn acceleration_mode_settles_on_the_commanded_acceleration() {
        let smoother = ReferenceSmoother::new(4.0, 4.0, 0.002);
        let mut state = SmootherState::new(Vector3::zeros(), Vector3::zeros(), 0.0, 0.0);
        let target = SmootherTarget::Acceleration {
            acceleration: Vector3::new(0.5, 0.0, 0.0),
            yaw_accel: 0.2,
        };
        for _ in 0..5000 {
            smoother.advance(&mut state, &target);
        }
        let r = state.reference();
        assert!((r.acceleration.x - 0.5).abs() < 1e-12);
        // θ'' applied directly: θ' = 0.2 t and θ = 0.1 t² after t = 10 s.
        assert!((r.yaw_rate - 2.0).abs() < 1e-11);
        assert!((r.yaw - 10.0).abs() < 1e-10);
    }
}
