use crate::flight::{
    command_for_acceleration, tracked_velocity_action, velocity_for_acceleration, ActionHead,
    Command, CommandKind,
};
use crate::planner::{PlannerInput, PlannerOutput};
use crate::world::World;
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

/// UAV `uav`'s normalised env action for the planner's decision, in the UAV's action head:
/// `command`: [`command_from_plan`] normalised for the UAV's kind; `tracked_velocity`: the
/// velocity whose tracking asks for the planned acceleration
/// ([`velocity_for_acceleration`]: `q̇ + τ u`), normalised, so the env's head reproduces `u`
/// (up to rounding, and unless a component of `q̇ + τ u` lies beyond the UAV's rate limits,
/// where it is clipped).
pub fn action_from_plan(
    world: &World,
    uav: usize,
    input: &PlannerInput,
    output: &PlannerOutput,
) -> Result<[f64; 4]> {
    let spec = &world.scenario().uavs[uav];
    if spec.action == ActionHead::TrackedVelocity {
        let desired = velocity_for_acceleration(&input.q_dot, &output.accel);
        return Ok(tracked_velocity_action(&desired, &spec.limits));
    }
    let command = command_from_plan(
        world.command_kind(uav)?,
        input,
        output,
        &format!("uav_{uav}"),
    )?;
    Ok(spec.limits.normalized_from_command(&command))
}
