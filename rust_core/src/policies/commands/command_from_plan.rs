use crate::flight::{command_for_acceleration, Command, CommandKind};
use crate::planner::{PlannerInput, PlannerOutput};
use crate::Result;

/// The command of kind `kind` that carries out the planner's decision over one period: the
/// flight module's [`command_for_acceleration`] of the planned acceleration (eq. (2)'s u) from
/// the planner's rates. `thrust_torque` is refused: the planner's references are meant for the
/// low-level controller.
pub fn command_from_plan(
    kind: CommandKind,
    input: &PlannerInput,
    output: &PlannerOutput,
    agent: &str,
) -> Result<Command> {
    command_for_acceleration(kind, &input.q_dot, &output.accel, input.dt, agent)
}
