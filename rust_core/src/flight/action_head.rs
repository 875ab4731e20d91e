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
                let a = action.map(|x| if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) });
                let desired = [
                    a[0] * limits.max_speed,
                    a[1] * limits.max_speed,
                    a[2] * limits.max_speed,
                    a[3] * limits.max_yaw_rate,
                ];
                let head = "the tracked_velocity head";
                let command =
                    velocity_tracking_command(kind, &desired, &q_dot(), limits, dt, head)?;
                Ok(limits.clamp(command))
            }
        }
    }
}
