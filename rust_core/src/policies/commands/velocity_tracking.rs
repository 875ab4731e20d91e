use nalgebra::Vector3;

use super::command_from_plan::command_from_plan;
use crate::planner::{
    bound_acceleration, integrate_reference, PlannerInput, PlannerMode, PlannerOutput,
};
use crate::world::World;
use crate::Result;

/// Time constant (s) of the velocity tracking of the non-APF reference policies.
pub const VELOCITY_TIME_CONSTANT: f64 = 0.5;

/// UAV `uav`'s normalised env action that steers its velocity towards `desired` (m/s, world
/// frame) with time constant [`VELOCITY_TIME_CONSTANT`], yaw rate towards zero, the acceleration
/// bounded by the UAV's limits, in the command kind the UAV flies (through the same
/// [`command_from_plan`] as the APF planner, so every reference policy drives the env alike).
pub fn velocity_tracking_action(
    world: &World,
    uav: usize,
    desired: &Vector3<f64>,
) -> Result<[f64; 4]> {
    let spec = &world.scenario().uavs[uav];
    let q = world.configuration(uav)?;
    let q_dot = world.configuration_rate(uav)?;
    let dt = world.scenario().decision_period;
    let raw = [
        (desired.x - q_dot[0]) / VELOCITY_TIME_CONSTANT,
        (desired.y - q_dot[1]) / VELOCITY_TIME_CONSTANT,
        (desired.z - q_dot[2]) / VELOCITY_TIME_CONSTANT,
        -q_dot[3] / VELOCITY_TIME_CONSTANT,
    ];
    let accel = bound_acceleration(raw, spec.limits.max_accel, spec.limits.max_yaw_accel);
    let input = PlannerInput {
        q,
        q_dot,
        measurement_coming: false,
        c_target_point: None,
        dt,
    };
    let output = PlannerOutput {
        mode: PlannerMode::GradientNavigation,
        reference: integrate_reference(&q, &q_dot, &accel, dt),
        accel,
    };
    let command = command_from_plan(
        world.command_kind(uav)?,
        &input,
        &output,
        &format!("uav_{uav}"),
    )?;
    Ok(spec.limits.normalized_from_command(&command))
}
