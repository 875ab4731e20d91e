//! The documented bounds on every size a user can set, checked before anything of that size is
//! allocated or iterated over (docs/reliability.md has the table). They are far above any
//! scenario the engine is meant for and low enough that the allocations they permit fit in memory.
use super::field_error::at;
use super::schema::Scenario;
use crate::{Error, Result};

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

/// Most readings drawn in one `SensorModel` sampling call (128 MiB of int64).
pub const MAX_SAMPLES: usize = 1 << 24;
/// Most belief values (`targets × classes`, summed over the worlds of a batch) one world or one
/// batch holds (2 GiB of f64 with their caches).
pub const MAX_BELIEF_VALUES: usize = 1 << 28;

/// Checks the size of a policy team (`field` names the argument): 1..=[`MAX_UAVS`].
pub fn check_team_size(field: &str, num_uavs: usize) -> Result<()> {
    if !(1..=MAX_UAVS).contains(&num_uavs) {
        return Err(Error::param(
            field,
            format!("must be in 1..={MAX_UAVS}, got {num_uavs}"),
        ));
    }
    Ok(())
}

/// Checks a count `n` of readings to draw against [`MAX_SAMPLES`].
pub fn check_sample_count(field: &str, n: usize) -> Result<()> {
    if n > MAX_SAMPLES {
        return Err(Error::param(
            field,
            format!("must be at most {MAX_SAMPLES}, got {n}"),
        ));
    }
    Ok(())
}

/// Checks `worlds` copies of `scenario`'s beliefs (`targets × classes` values each) against
/// [`MAX_BELIEF_VALUES`]; `field` names the argument that sets `worlds`.
pub fn check_belief_values(field: &str, scenario: &Scenario, worlds: usize) -> Result<()> {
    let values = belief_values(scenario).saturating_mul(worlds);
    if values > MAX_BELIEF_VALUES {
        return Err(Error::param(
            field,
            format!(
                "{worlds} world(s) of {} targets × {} classes × {} belief copies hold {values} \
                 belief values, at most {MAX_BELIEF_VALUES}",
                scenario.targets.len(),
                scenario.num_classes,
                belief_copies(scenario)
            ),
        ));
    }
    Ok(())
}

/// Copies of the beliefs one world holds: the union, and one per UAV when each UAV has its own
/// (`communication.mode` other than `central`).
fn belief_copies(scenario: &Scenario) -> usize {
    scenario.communication.belief_copies(scenario.uavs.len())
}

/// Belief values one world of `scenario` may hold (`targets × classes × copies`).
fn belief_values(scenario: &Scenario) -> usize {
    scenario
        .targets
        .len()
        .saturating_mul(scenario.num_classes)
        .saturating_mul(belief_copies(scenario))
}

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
    let beliefs = belief_values(scenario);
    if beliefs > MAX_BELIEF_VALUES {
        return Err(at(
            "targets",
            format!(
                "{} targets × {} classes × {} belief copies are {beliefs} belief values, at most \
                 {MAX_BELIEF_VALUES}",
                scenario.targets.len(),
                scenario.num_classes,
                belief_copies(scenario)
            ),
        ));
    }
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
