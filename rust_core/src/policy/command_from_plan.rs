use nalgebra::Vector3;

use crate::flight::{Command, CommandKind};
use crate::planner::{PlannerInput, PlannerOutput};
use crate::{Error, Result};

/// The command of kind `kind` that carries out the planner's decision over one period:
/// `accel` is the planned acceleration itself (eq. (2)'s u), `velocity` the velocity it reaches
/// at the end of the period, `waypoint` the reference `q_r(t + dt)` of eq. (12) relative to `q`.
/// `thrust_torque` is refused: the planner's references are meant for the low-level controller.
pub fn command_from_plan(
    kind: CommandKind,
    input: &PlannerInput,
    output: &PlannerOutput,
    agent: &str,
) -> Result<Command> {
    let (q, q_dot, a, dt) = (&input.q, &input.q_dot, &output.accel, input.dt);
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
        CommandKind::Waypoint => {
            let r = &output.reference;
            Command::Waypoint {
                offset: Vector3::new(r[0] - q[0], r[1] - q[1], r[2] - q[2]),
                yaw_offset: r[3] - q[3],
            }
        }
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
