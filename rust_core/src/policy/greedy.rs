use nalgebra::Vector3;

use super::apf_team::measurement_coming;
use super::command_from_plan::command_from_plan;
use crate::planner::{
    bound_acceleration, integrate_reference, PlannerInput, PlannerMode, PlannerOutput,
};
use crate::world::World;
use crate::Result;

/// Time constant (s) of the greedy policy's velocity tracking.
const VELOCITY_TIME_CONSTANT: f64 = 0.5;

/// The leaderboard's greedy baseline: each live UAV flies straight (no obstacle avoidance) to
/// the point above the known target with the highest information value for its own sensor
/// (the nearest among equals), at its current altitude, and holds still while a measurement is
/// coming. Writes normalised env actions; disabled UAVs (and UAVs with nothing to gain) get a
/// braking action.
pub fn greedy_actions(world: &World, actions: &mut [[f64; 4]]) -> Result<()> {
    let scenario = world.scenario();
    let alive = world.alive();
    for (uav, action) in actions.iter_mut().enumerate().take(world.num_uavs()) {
        *action = [0.0; 4];
        if !alive[uav] {
            continue;
        }
        let spec = &scenario.uavs[uav];
        let q = world.configuration(uav)?;
        let q_dot = world.configuration_rate(uav)?;
        let here = Vector3::new(q[0], q[1], q[2]);
        let mut goal: Option<(f64, f64, Vector3<f64>)> = None;
        for t in 0..world.num_targets() {
            let value = world.information_value(uav, t)?;
            if value <= 0.0 || !world.target_known(t)? {
                continue;
            }
            let p = world.target_pose(t)?.translation.vector;
            let above = Vector3::new(p.x, p.y, q[2]);
            let d = (above - here).norm();
            let better = goal
                .is_none_or(|(v, dist, _)| value > v + 1e-12 || (value >= v - 1e-12 && d < dist));
            if better {
                goal = Some((value, d, above));
            }
        }
        let desired = match goal {
            Some((_, d, above)) if !measurement_coming(world, uav)? && d > 0.0 => {
                (above - here) * (spec.limits.max_speed.min(d) / d)
            }
            _ => Vector3::zeros(),
        };
        let dt = scenario.decision_period;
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
        *action = spec.limits.normalized_from_command(&command);
    }
    Ok(())
}
