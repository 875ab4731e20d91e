//! The documented bounds on every size a user can set, checked before anything of that size is
//! allocated or iterated over (docs/reliability.md has the table). They are far above any
//! scenario the engine is meant for and low enough that the allocations they permit fit in memory.
use super::field_error::at;
use super::schema::Scenario;
use crate::Result;

/// Most UAVs in a scenario (the pairwise UAV checks are quadratic in it).
pub const MAX_UAVS: usize = 1024;
/// Most targets in a scenario.
pub const MAX_TARGETS: usize = 65_536;
/// Most obstacles (fixed and moving) in a scenario.
pub const MAX_OBSTACLES: usize = 65_536;
/// Most waypoints of one moving obstacle.
pub const MAX_WAYPOINTS: usize = 4096;
/// Most slots of each kind (`observation.target_slots`, `obstacle_slots`, `uav_slots`).
pub const MAX_OBSERVATION_SLOTS: usize = 4096;
/// Most values in one agent's observation vector.
pub const MAX_OBSERVATION_SIZE: usize = 1 << 20;
/// Most values in one world's observations of every agent (`num_uavs × observation size`).
pub const MAX_WORLD_OBSERVATION: usize = 1 << 24;
/// Most physics sub-steps per decision step (`decision_period / physics_dt`).
pub const MAX_SUBSTEPS_PER_DECISION: f64 = 1e6;

fn at_most(path: &str, value: usize, bound: usize) -> Result<()> {
    if value > bound {
        return Err(at(path, format!("must be at most {bound}, got {value}")));
    }
    Ok(())
}

/// Checks the scenario's counts against the bounds above (before its objects are built).
pub(crate) fn check_counts(scenario: &Scenario) -> Result<()> {
    at_most("uavs", scenario.uavs.len(), MAX_UAVS)?;
    at_most("targets", scenario.targets.len(), MAX_TARGETS)?;
    at_most("obstacles", scenario.obstacles.len(), MAX_OBSTACLES)?;
    let slots = &scenario.observation;
    at_most(
        "observation.target_slots",
        slots.target_slots,
        MAX_OBSERVATION_SLOTS,
    )?;
    at_most(
        "observation.obstacle_slots",
        slots.obstacle_slots,
        MAX_OBSERVATION_SLOTS,
    )?;
    at_most(
        "observation.uav_slots",
        slots.uav_slots,
        MAX_OBSERVATION_SLOTS,
    )?;
    for (i, obstacle) in scenario.obstacles.iter().enumerate() {
        if let super::schema::MotionSpec::Waypoints { points, .. } = &obstacle.motion {
            at_most(
                &format!("obstacles[{i}].motion.points"),
                points.len(),
                MAX_WAYPOINTS,
            )?;
        }
    }
    Ok(())
}

/// Checks the size of the observations the scenario's layout gives (called once the counts are
/// known to be bounded, so the layout is cheap to build).
pub(crate) fn check_observation_size(scenario: &Scenario) -> Result<()> {
    let size = crate::observation::agent_layout(scenario).size();
    if size > MAX_OBSERVATION_SIZE {
        return Err(at(
            "observation",
            format!("gives {size} values per agent, at most {MAX_OBSERVATION_SIZE}"),
        ));
    }
    if size.saturating_mul(scenario.uavs.len()) > MAX_WORLD_OBSERVATION {
        return Err(at(
            "observation",
            format!(
                "gives {size} values for each of {} UAVs, at most {MAX_WORLD_OBSERVATION} in all",
                scenario.uavs.len()
            ),
        ));
    }
    Ok(())
}
