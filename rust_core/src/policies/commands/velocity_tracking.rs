use nalgebra::Vector3;

use crate::flight::{tracked_velocity_action, velocity_tracking_command, ActionHead};
use crate::world::World;
use crate::Result;

/// UAV `uav`'s normalised env action that steers its velocity towards `desired` (m/s, world
/// frame) and its yaw rate towards zero, in the UAV's action head:
/// - `command`: the command of the UAV's kind that the flight module's tracking loop gives
///   ([`velocity_tracking_command`], time constant
///   [`VELOCITY_TIME_CONSTANT`](crate::flight::VELOCITY_TIME_CONSTANT), the acceleration bounded
///   by the UAV's limits);
/// - `tracked_velocity`: the desired velocity itself, normalised
///   ([`tracked_velocity_action`]); the env's head then runs the same loop, so the UAV flies as
///   it would under the command head (a learned policy imitating these labels learns velocities).
pub fn velocity_tracking_action(
    world: &World,
    uav: usize,
    desired: &Vector3<f64>,
) -> Result<[f64; 4]> {
    let spec = &world.scenario().uavs[uav];
    let desired = [desired.x, desired.y, desired.z, 0.0];
    if spec.action == ActionHead::TrackedVelocity {
        return Ok(tracked_velocity_action(&desired, &spec.limits));
    }
    let command = velocity_tracking_command(
        world.command_kind(uav)?,
        &desired,
        &world.configuration_rate(uav)?,
        &spec.limits,
        world.scenario().decision_period,
        &format!("uav_{uav}"),
    )?;
    Ok(spec.limits.normalized_from_command(&command))
}
