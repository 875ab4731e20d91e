use nalgebra::Vector3;

use super::apf_team::measurement_coming;
use super::commands::velocity_tracking_action;
use crate::planner::PlannerParams;
use crate::world::World;
use crate::Result;

/// The leaderboard's greedy baseline: each live UAV flies straight (no obstacle avoidance) to
/// the point above the known target with the highest information value for its own sensor
/// (the nearest among equals), at its current altitude, and holds still while a measurement is
/// coming. Writes normalised env actions; disabled UAVs (and UAVs with nothing to gain) get a
/// braking action.
pub fn greedy_actions(world: &World, actions: &mut [[f64; 4]]) -> Result<()> {
    let scenario = world.scenario();
    let alive = world.alive();
    // A measurement of any target the UAV still values holds it (no thresholds, per-UAV values).
    let every_value = PlannerParams {
        attraction_min_value: 0.0,
        ..PlannerParams::default()
    };
    for (uav, action) in actions.iter_mut().enumerate().take(world.num_uavs()) {
        *action = [0.0; 4];
        if !alive[uav] {
            continue;
        }
        let spec = &scenario.uavs[uav];
        let q = world.configuration(uav)?;
        let here = Vector3::new(q[0], q[1], q[2]);
        let mut goal: Option<(f64, f64, Vector3<f64>)> = None;
        for t in 0..world.num_targets() {
            let value = world.information_value(uav, t)?;
            if value <= 0.0 || !world.uav_knows_target(uav, t)? {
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
            Some((_, d, above)) if !measurement_coming(world, uav, &every_value)? && d > 0.0 => {
                (above - here) * (spec.limits.max_speed.min(d) / d)
            }
            _ => Vector3::zeros(),
        };
        *action = velocity_tracking_action(world, uav, &desired)?;
    }
    Ok(())
}
