//! The documented bounds on every size a user can set, checked before anything of that size is
//! allocated or iterated over (docs/reliability.md has the table). They are far above any
//! scenario the engine is meant for and low enough that the allocations they permit fit in memory.
use super::field_error::at;
use super::schema::Scenario;
// The sampling limit lives with the sensor models that enforce it; listed here with the rest.
pub use crate::info::{check_sample_count, MAX_SAMPLES};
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

/// Most bytes of beliefs (every copy's PMFs and their caches, see [`belief_bytes`], summed over
/// the worlds of a batch) one world or one batch holds: 512 MiB. A snapshot holds them once more
/// and a restore or an unpickle builds another copy beside the bytes, so the whole lifecycle
/// (state, snapshot, restore, pickle) stays within 4 GB.
pub const MAX_BELIEF_BYTES: usize = 1 << 29;

/// Bytes one copy of one target's belief takes: its PMF (8 per class) and the vector holding it
/// (24), its cached entropy (8) and its cached information value under each distinct sensor
/// model (8 each).
fn target_belief_bytes(num_classes: usize, sensors: usize) -> usize {
    num_classes
        .saturating_mul(8)
        .saturating_add(32)
        .saturating_add(sensors.saturating_mul(8))
}

/// Distinct sensor models of the scenario's UAVs (a world caches information values per model).
fn distinct_sensors(scenario: &Scenario) -> usize {
    let mut seen: Vec<&super::schema::SensorSpec> = Vec::new();
    for uav in &scenario.uavs {
        if !seen.contains(&&uav.sensor) {
            seen.push(&uav.sensor);
        }
    }
    seen.len()
}

/// Bytes of beliefs one world of `scenario` holds at most: every copy (see `belief_copies`) of
/// every target's belief with its caches.
pub fn belief_bytes(scenario: &Scenario) -> usize {
    scenario
        .targets
        .len()
        .saturating_mul(belief_copies(scenario))
        .saturating_mul(target_belief_bytes(
            scenario.num_classes,
            distinct_sensors(scenario),
        ))
}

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

/// Checks `worlds` copies of `scenario`'s beliefs ([`belief_bytes`] each) against
/// [`MAX_BELIEF_BYTES`]; `field` names the argument that sets `worlds`.
pub fn check_belief_values(field: &str, scenario: &Scenario, worlds: usize) -> Result<()> {
    let bytes = belief_bytes(scenario).saturating_mul(worlds);
    if bytes > MAX_BELIEF_BYTES {
        return Err(Error::param(
            field,
            format!(
                "{worlds} world(s) of {} targets × {} classes × {} belief copies hold {bytes} \
                 bytes of beliefs, at most {MAX_BELIEF_BYTES} (512 MiB)",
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
    let beliefs = belief_bytes(scenario);
    if beliefs > MAX_BELIEF_BYTES {
        return Err(at(
            "targets",
            format!(
                "{} targets × {} classes × {} belief copies are {beliefs} bytes of beliefs, at \
                 most {MAX_BELIEF_BYTES} (512 MiB)",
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
    let size = super::observation_layout::agent_layout(scenario).size();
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
