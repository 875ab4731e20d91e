//! What a UAV's normalised env action means: a command of its kind, or a velocity tracked by the
//! loop of [`velocity_tracking`](super::velocity_tracking).
use serde::{Deserialize, Serialize};

use super::command::{Command, CommandKind, CommandLimits};
use super::velocity_tracking::velocity_tracking_command;
use crate::Result;

/// How the env turns a UAV's action `a ∈ [-1, 1]⁴` into the command its vehicle flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionHead {
    /// `a` is a normalised command of the UAV's command kind
    /// ([`CommandLimits::command_from_normalized`]).
    #[default]
    Command,
    /// `a` is a desired velocity `[vx, vy, vz] = a[0..3] · max_speed` (m/s, world frame) and yaw
    /// rate `a[3] · max_yaw_rate` (rad/s), tracked every decision step by the reference
    /// policies' first-order loop ([`velocity_tracking_command`]) into a command of the UAV's
    /// kind (accel, velocity or waypoint; not thrust_torque).
    TrackedVelocity,
}

/// The desired rates `[vx, vy, vz, yaw_rate]` (m/s, rad/s) a `TrackedVelocity` action means:
/// `a[0..3] · max_speed`, `a[3] · max_yaw_rate`, `a` clipped to [-1, 1] (NaN as 0).
pub fn desired_velocity(action: &[f64; 4], limits: &CommandLimits) -> [f64; 4] {
    let a = action.map(|x| if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) });
    let scale = [
        limits.max_speed,
        limits.max_speed,
        limits.max_speed,
        limits.max_yaw_rate,
    ];
    std::array::from_fn(|i| a[i] * scale[i])
}

/// The `TrackedVelocity` action that asks for the rates `desired` (`[vx, vy, vz, yaw_rate]`, m/s
/// and rad/s): the inverse of [`desired_velocity`], `desired / [max_speed ×3, max_yaw_rate]`,
/// each component clipped to [-1, 1] (a rate beyond the UAV's limit asks for the limit).
pub fn tracked_velocity_action(desired: &[f64; 4], limits: &CommandLimits) -> [f64; 4] {
    let scale = [
        limits.max_speed,
        limits.max_speed,
        limits.max_speed,
        limits.max_yaw_rate,
    ];
    std::array::from_fn(|i| (desired[i] / scale[i]).clamp(-1.0, 1.0))
}

impl ActionHead {
    /// The command that `action` (clipped to [-1, 1], NaN as 0) means for a UAV of command kind
    /// `kind`, limits `limits`, rates `q_dot()` (`[vx, vy, vz, yaw_rate]`, asked for only by the
    /// tracking head: it costs trigonometry) and decision period `dt`
    /// (s). Errors ([`crate::Error::InvalidAction`]) for `TrackedVelocity` with a
    /// `thrust_torque` kind (which scenario validation refuses).
    pub fn command(
        self,
        kind: CommandKind,
        action: &[f64; 4],
        q_dot: impl FnOnce() -> [f64; 4],
        limits: &CommandLimits,
        dt: f64,
    ) -> Result<Command> {
        match self {
            ActionHead::Command => Ok(limits.command_from_normalized(kind, action)),
            ActionHead::TrackedVelocity => {
                let desired = desired_velocity(action, limits);
                let head = "the tracked_velocity head";
                let command =
                    velocity_tracking_command(kind, &desired, &q_dot(), limits, dt, head)?;
                Ok(limits.clamp(command))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_desired_velocity_within_the_limits_round_trips_through_the_action() {
        let limits = CommandLimits::default();
        let desired = [
            0.7 * limits.max_speed,
            -0.2,
            0.0,
            -0.5 * limits.max_yaw_rate,
        ];
        let back = desired_velocity(&tracked_velocity_action(&desired, &limits), &limits);
        for i in 0..4 {
            assert!(
                (back[i] - desired[i]).abs() < 1e-12,
                "{desired:?} -> {back:?}"
            );
        }
        // Beyond the limits the action asks for the limit; NaN asks for nothing.
        let fast = tracked_velocity_action(&[3.0 * limits.max_speed, 0.0, 0.0, 0.0], &limits);
        assert_eq!(fast[0], 1.0);
        assert_eq!(
            desired_velocity(&[f64::NAN, 2.0, 0.0, 0.0], &limits)[..2],
            [0.0, limits.max_speed]
        );
    }
}
