//! The velocity-tracking loop every velocity-thinking policy flies through, and the conversion of
//! a planned acceleration into a command of a UAV's kind. The reference policies (greedy, the
//! grid pilots) and the env's `tracked_velocity` action head use the same loop, so a learned
//! policy that outputs velocities drives a UAV exactly as they do.
use nalgebra::Vector3;

use super::command::{Command, CommandKind, CommandLimits};
use crate::{Error, Result};

/// Time constant (s) of the first-order velocity tracking: the commanded acceleration is
/// `(v_desired − v) / VELOCITY_TIME_CONSTANT`, bounded by the UAV's limits.
pub const VELOCITY_TIME_CONSTANT: f64 = 0.5;

/// How far ahead (s) along the planned velocity a `waypoint` command points.
pub const WAYPOINT_LOOKAHEAD: f64 = 1.0;

/// Scales the translational part of `accel` down to `max_accel` (keeping its direction) and
/// clamps the yaw part to `±max_yaw_accel`.
pub fn bound_acceleration(mut accel: [f64; 4], max_accel: f64, max_yaw_accel: f64) -> [f64; 4] {
    let translational = (accel[0] * accel[0] + accel[1] * accel[1] + accel[2] * accel[2]).sqrt();
    if translational > max_accel {
        let scale = max_accel / translational;
        accel[..3].iter_mut().for_each(|a| *a *= scale);
    }
    accel[3] = accel[3].max(-max_yaw_accel).min(max_yaw_accel);
    accel
}

/// The acceleration `[ax, ay, az, yaw_accel]` that steers the rates `q_dot = [vx, vy, vz,
/// yaw_rate]` towards `desired` (same layout; m/s and rad/s) with time constant
/// [`VELOCITY_TIME_CONSTANT`], bounded by `limits.max_accel` and `limits.max_yaw_accel`.
pub fn tracking_acceleration(
    desired: &[f64; 4],
    q_dot: &[f64; 4],
    limits: &CommandLimits,
) -> [f64; 4] {
    let raw = std::array::from_fn(|i| (desired[i] - q_dot[i]) / VELOCITY_TIME_CONSTANT);
    bound_acceleration(raw, limits.max_accel, limits.max_yaw_accel)
}

/// The desired rates whose tracking asks for the acceleration `accel` from the rates `q_dot`:
/// `q_dot + VELOCITY_TIME_CONSTANT · accel`, the inverse of [`tracking_acceleration`] (exact
/// while `accel` is within the bounds, as a planner's bounded acceleration is).
pub fn velocity_for_acceleration(q_dot: &[f64; 4], accel: &[f64; 4]) -> [f64; 4] {
    std::array::from_fn(|i| q_dot[i] + VELOCITY_TIME_CONSTANT * accel[i])
}

/// The command of kind `kind` that carries out the acceleration `accel` (eq. (2)'s u) over one
/// decision period `dt` from the rates `q_dot`: `accel` is `accel` itself, `velocity` the
/// velocity it reaches at the end of the period, `waypoint` the point [`WAYPOINT_LOOKAHEAD`]
/// ahead at that velocity (the direction of eq. (12)'s reference `q_r(t + dt)`, far enough for
/// the smoother: a waypoint only one period ahead would leave the UAV crawling).
/// `thrust_torque` is refused ([`Error::InvalidAction`] naming `agent`): accelerations are meant
/// for the low-level controller.
pub fn command_for_acceleration(
    kind: CommandKind,
    q_dot: &[f64; 4],
    accel: &[f64; 4],
    dt: f64,
    agent: &str,
) -> Result<Command> {
    let reached: [f64; 4] = std::array::from_fn(|i| q_dot[i] + accel[i] * dt);
    Ok(match kind {
        CommandKind::Accel => Command::Accel {
            accel: Vector3::new(accel[0], accel[1], accel[2]),
            yaw_accel: accel[3],
        },
        CommandKind::Velocity => Command::Velocity {
            velocity: Vector3::new(reached[0], reached[1], reached[2]),
            yaw_rate: reached[3],
        },
        CommandKind::Waypoint => Command::Waypoint {
            offset: Vector3::new(reached[0], reached[1], reached[2]) * WAYPOINT_LOOKAHEAD,
            yaw_offset: reached[3] * WAYPOINT_LOOKAHEAD,
        },
        CommandKind::ThrustTorque => {
            return Err(Error::InvalidAction {
                agent: agent.to_string(),
                message: "planned accelerations drive accel, velocity or waypoint commands, not \
                          thrust_torque"
                    .into(),
            })
        }
    })
}

/// The command of kind `kind` that tracks the velocity `desired` (`[vx, vy, vz, yaw_rate]`, m/s
/// and rad/s) from the rates `q_dot` over one decision period `dt`: [`tracking_acceleration`]
/// then [`command_for_acceleration`].
pub fn velocity_tracking_command(
    kind: CommandKind,
    desired: &[f64; 4],
    q_dot: &[f64; 4],
    limits: &CommandLimits,
    dt: f64,
    agent: &str,
) -> Result<Command> {
    let accel = tracking_acceleration(desired, q_dot, limits);
    command_for_acceleration(kind, q_dot, &accel, dt, agent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acceleration_is_the_velocity_error_over_the_time_constant_within_the_bound() {
        let limits = CommandLimits::default();
        // Error 0.6 m/s along x: 1.2 m/s² < 3, unbounded.
        let a = tracking_acceleration(&[0.6, 0.0, 0.0, 0.0], &[0.0; 4], &limits);
        assert!((a[0] - 0.6 / VELOCITY_TIME_CONSTANT).abs() < 1e-12, "{a:?}");
        // Error 3 m/s along x and y: raw norm 6·√2, scaled to max_accel keeping the direction.
        let a = tracking_acceleration(&[3.0, -3.0, 0.0, 0.0], &[0.0; 4], &limits);
        assert!((a[0].hypot(a[1]) - limits.max_accel).abs() < 1e-12, "{a:?}");
        assert!((a[0] + a[1]).abs() < 1e-12, "{a:?}");
    }

    #[test]
    fn the_velocity_for_a_bounded_acceleration_is_tracked_back_into_it() {
        let limits = CommandLimits::default();
        let q_dot = [1.2, -0.4, 0.3, 0.2];
        for accel in [[2.0, -1.0, 0.5, 0.3], [0.0; 4], [-2.9, 0.0, 0.0, -0.1]] {
            let desired = velocity_for_acceleration(&q_dot, &accel);
            let back = tracking_acceleration(&desired, &q_dot, &limits);
            for i in 0..4 {
                assert!((back[i] - accel[i]).abs() < 1e-12, "{accel:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn thrust_torque_is_refused_naming_the_agent() {
        let err = command_for_acceleration(
            CommandKind::ThrustTorque,
            &[0.0; 4],
            &[0.0; 4],
            0.1,
            "uav_2",
        )
        .unwrap_err();
        assert!(matches!(err, Error::InvalidAction { ref agent, .. } if agent == "uav_2"));
    }
}
