use nalgebra::Vector3;

use crate::flight::velocity_tracking_command;
use crate::world::World;
use crate::Result;

/// UAV `uav`'s normalised env action that steers its velocity towards `desired` (m/s, world
/// frame) and its yaw rate towards zero through the flight module's tracking loop
/// ([`velocity_tracking_command`], time constant
/// [`VELOCITY_TIME_CONSTANT`](crate::flight::VELOCITY_TIME_CONSTANT), the acceleration bounded
/// by the UAV's limits), in the command kind the UAV flies: the loop the env's
/// `tracked_velocity` action head runs, so every reference policy drives the env alike.
pub fn velocity_tracking_action(
    world: &World,
    uav: usize,
    desired: &Vector3<f64>,
) -> Result<[f64; 4]> {
    let spec = &world.scenario().uavs[uav];
    let command = velocity_tracking_command(
        world.command_kind(uav)?,
        &[desired.x, desired.y, desired.z, 0.0],
        &world.configuration_rate(uav)?,
        &spec.limits,
        world.scenario().decision_period,
        &format!("uav_{uav}"),
    )?;
    Ok(spec.limits.normalized_from_command(&command))
}
