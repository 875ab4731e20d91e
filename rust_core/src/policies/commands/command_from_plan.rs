use nalgebra::Vector3;

use crate::flight::{Command, CommandKind};
use crate::planner::{PlannerInput, PlannerOutput};
use crate::{Error, Result};

/// How far ahead (s) along the planned velocity a `waypoint` command points.
pub const WAYPOINT_LOOKAHEAD: f64 = 1.0;

/// The command of kind `kind` that carries out the planner's decision over one period:
/// `accel` is the planned acceleration itself (eq. (2)'s u), `velocity` the velocity it reaches
/// at the end of the period, `waypoint` the point [`WAYPOINT_LOOKAHEAD`] ahead at that velocity
/// (the direction of eq. (12)'s reference `q_r(t + dt)`, far enough for the smoother).
/// `thrust_torque` is refused: the planner's references are meant for the low-level controller.
pub fn command_from_plan(
    kind: CommandKind,
    input: &PlannerInput,
    output: &PlannerOutput,
    agent: &str,
) -> Result<Command> {
    let (q_dot, a, dt) = (&input.q_dot, &output.accel, input.dt);
    Ok(match kind {
        CommandKind::Accel => Command::Accel {
            accel: Vector3::new(a[0], a[1], a[2]),
            yaw_accel: a[3],
        },
        CommandKind::Velocity => Command::Velocity {
            velocity: Vector3::new(
                q_dot[0] + a[0] * dt,
                q_dot[1] + a[1] * dt,
                q_dot[2] + a[2] * dt,
            ),
            yaw_rate: q_dot[3] + a[3] * dt,
        },
        // A waypoint one lookahead ahead along the planned velocity: the controller's position
        // smoother needs about that long to follow, so a waypoint only one period ahead (the
        // literal q_r(t + dt)) would leave the UAV crawling.
        CommandKind::Waypoint => Command::Waypoint {
            offset: Vector3::new(
                (q_dot[0] + a[0] * dt) * WAYPOINT_LOOKAHEAD,
                (q_dot[1] + a[1] * dt) * WAYPOINT_LOOKAHEAD,
                (q_dot[2] + a[2] * dt) * WAYPOINT_LOOKAHEAD,
            ),
            yaw_offset: (q_dot[3] + a[3] * dt) * WAYPOINT_LOOKAHEAD,
        },
        CommandKind::ThrustTorque => {
            return Err(Error::InvalidAction {
                agent: agent.to_string(),
                message: "the APF planner drives accel, velocity or waypoint commands, not \
                          thrust_torque"
                    .into(),
            })
        }
    })
}
