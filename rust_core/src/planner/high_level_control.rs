use crate::flight::bound_acceleration;

/// High-level control, eq. (12): the reference one decision period ahead,
/// `q_r(t + dt) = q + q̇ dt − ½ (∇U ⊘ [M, M, M, I]) dt²`.
///
/// `mass` is M (kg) and `yaw_inertia` I (kg m², about the body z axis). `damping` (1/s) adds
/// `−damping · q̇` to the acceleration `−∇U ⊘ [M, M, M, I]` (0 gives the paper's form; a little
/// damping keeps the UAV from orbiting a target's well). The acceleration is bounded to
/// `max_accel` (m/s²) and `max_yaw_accel` (rad/s²), as the vehicle's limits would clip it anyway.
/// Returns the reference and the bounded acceleration it implies.
#[allow(clippy::too_many_arguments)]
pub fn high_level_reference(
    q: &[f64; 4],
    q_dot: &[f64; 4],
    gradient: &[f64; 4],
    mass: f64,
    yaw_inertia: f64,
    damping: f64,
    max_accel: f64,
    max_yaw_accel: f64,
    dt: f64,
) -> ([f64; 4], [f64; 4]) {
    let inertia = [mass, mass, mass, yaw_inertia];
    let accel = bound_acceleration(
        std::array::from_fn(|i| -gradient[i] / inertia[i] - damping * q_dot[i]),
        max_accel,
        max_yaw_accel,
    );
    (integrate_reference(q, q_dot, &accel, dt), accel)
}

/// Where eq. (2) (noise off) takes `q` in `dt` under the constant acceleration `accel`.
pub fn integrate_reference(q: &[f64; 4], q_dot: &[f64; 4], accel: &[f64; 4], dt: f64) -> [f64; 4] {
    std::array::from_fn(|i| q[i] + q_dot[i] * dt + 0.5 * accel[i] * dt * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// eq. (12) with one obstacle of eq. (10) at ζ = 2 m and the default gains (η1 = 40 m³/s²,
    /// d0 = 6 m): the commanded acceleration is η1 (1/ζ − 1/d0) / ζ² / M = 40 · (1/3) / 4 =
    /// 3.333 m/s² away from it (the figure `PlannerParams::eta1` documents), and the reference
    /// moves ½ a dt² that way from rest.
    #[test]
    fn repulsion_strength_at_two_metres_is_the_documented_figure() {
        use crate::planner::{total_potential, DistanceSample, PlannerParams, PotentialInputs};
        let params = PlannerParams::default();
        // ζ grows with x: the obstacle lies towards −x.
        let obstacle = [DistanceSample {
            distance: 2.0,
            gradient: [1.0, 0.0, 0.0, 0.0],
        }];
        let inputs = PotentialInputs {
            obstacles: &obstacle,
            ..Default::default()
        };
        let (_, gradient) = total_potential(&inputs, &params);
        let (reference, accel) = high_level_reference(
            &[0.0; 4], &[0.0; 4], &gradient, 1.0, 0.02, 1.0, 100.0, 100.0, 0.1,
        );
        assert!((accel[0] - 10.0 / 3.0).abs() < 1e-12, "{accel:?}");
        assert!((reference[0] - 0.5 * (10.0 / 3.0) * 0.01).abs() < 1e-12);
        // Twice the mass, half the acceleration (eq. (12)'s ⊘ M).
        let (_, heavy) = high_level_reference(
            &[0.0; 4], &[0.0; 4], &gradient, 2.0, 0.02, 1.0, 100.0, 100.0, 0.1,
        );
        assert!((heavy[0] - 5.0 / 3.0).abs() < 1e-12, "{heavy:?}");
    }

    #[test]
    fn unbounded_reference_is_the_papers_formula() {
        let q = [1.0, 2.0, 3.0, 0.5];
        let q_dot = [0.5, -0.2, 0.1, 0.05];
        let grad = [0.3, -0.6, 0.9, 0.02];
        let (m, i, dt) = (1.5, 0.03, 0.1);
        let (r, _) = high_level_reference(&q, &q_dot, &grad, m, i, 0.0, 1e9, 1e9, dt);
        let div = [m, m, m, i];
        for k in 0..4 {
            let expected = q[k] + q_dot[k] * dt - 0.5 * grad[k] / div[k] * dt * dt;
            assert!((r[k] - expected).abs() < 1e-15);
        }
    }

    #[test]
    fn acceleration_is_bounded_in_direction() {
        let (_, a) = high_level_reference(
            &[0.0; 4],
            &[0.0; 4],
            &[-30.0, -40.0, 0.0, -5.0],
            1.0,
            1.0,
            0.0,
            2.0,
            1.0,
            0.1,
        );
        assert!((a[0] - 1.2).abs() < 1e-12 && (a[1] - 1.6).abs() < 1e-12);
        assert_eq!(a[3], 1.0);
    }
}
