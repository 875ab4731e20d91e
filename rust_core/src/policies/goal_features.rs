//! What a goal choice over the informative greedy knows of one candidate target: the features
//! the look-ahead records beside its rollout gains, and the learned switch rule reads.
use super::InformativeGreedyTeam;
use crate::interrupt::Poll;
use crate::world::World;
use crate::Result;

/// The number of features of one candidate goal ([`goal_features`]).
pub const GOAL_FEATURES: usize = 8;

/// Radius (m) around a candidate target within which other targets' values count as its
/// neighbourhood's (feature 6): about two measuring footprints of the suite's sensors.
pub const NEIGHBOURHOOD_RADIUS: f64 = 20.0;

/// Farthest a teammate is counted at (feature 5), in units of 100 m: beyond it, or with no live
/// teammate, the feature is this.
const FAR_TEAMMATE: f64 = 5.0;

/// The features of target `target` as UAV `uav`'s goal, given the goals `goals[..uav]` of the
/// UAVs before it (what the informative greedy's ranking reads), in this order:
///
/// 0. the information value `V` of the target to the UAV, bits (eq. (11));
/// 1. the path length `L` to the target's measuring cells, in units of 100 m;
/// 2. `ln(V / (L + length_offset))`, the log of the greedy's own score (1/m);
/// 3. 1 if an earlier UAV in contact with this one has taken the target, else 0;
/// 4. the straight-line distance to the target, in units of 100 m;
/// 5. the straight-line distance from the target to the nearest other live UAV, in units of
///    100 m (at most 5);
/// 6. the summed `V` of the other targets the UAV knows within [`NEIGHBOURHOOD_RADIUS`] of the
///    target, bits;
/// 7. the share of the team's distance budget still to fly, in [0, 1] (1 without a budget).
///
/// `team_budget` is the team's distance budget (m, summed over the UAVs; `INFINITY` for none).
/// Needs the team's pilot built (after its first decision's preparation).
pub fn goal_features(
    team: &mut InformativeGreedyTeam,
    world: &World,
    uav: usize,
    goals: &[Option<usize>],
    target: usize,
    team_budget: f64,
    poll: &mut Poll,
) -> Result<[f64; GOAL_FEATURES]> {
    let value = world.information_value(uav, target)?;
    let length = team.path_length(world, uav, target, poll)?;
    let taken = (0..uav)
        .filter(|&e| world.in_contact(uav, e))
        .any(|e| goals[e] == Some(target));
    let at = world.target_pose(target)?.translation.vector;
    let here = world.uav_pose(uav)?.translation.vector;
    let alive = world.alive();
    let mut nearest_teammate = FAR_TEAMMATE;
    for other in (0..world.num_uavs()).filter(|&o| o != uav && alive[o]) {
        let d = (world.uav_pose(other)?.translation.vector - at).norm() / 100.0;
        nearest_teammate = nearest_teammate.min(d);
    }
    let mut neighbourhood = 0.0;
    for other in (0..world.num_targets()).filter(|&o| o != target) {
        if world.uav_knows_target(uav, other)?
            && (world.target_pose(other)?.translation.vector - at).norm() <= NEIGHBOURHOOD_RADIUS
        {
            neighbourhood += world.information_value(uav, other)?.max(0.0);
        }
    }
    let budget_left = if team_budget.is_finite() && team_budget > 0.0 {
        (1.0 - world.team_distance_flown() / team_budget).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let offset = team.params().length_offset;
    Ok([
        value,
        length / 100.0,
        (value.max(f64::MIN_POSITIVE) / (length + offset)).ln(),
        f64::from(u8::from(taken)),
        (at - here).norm() / 100.0,
        nearest_teammate,
        neighbourhood,
        budget_left,
    ])
}

/// The inputs of a choice between the greedy's own goal and a candidate: the greedy goal's
/// features, then the candidate's (what [`ScoredChoice`](crate::policies::ScoredChoice) records
/// and a [`SwitchNetwork`](crate::policies::SwitchNetwork) reads).
pub fn choice_features(
    own: &[f64; GOAL_FEATURES],
    theirs: &[f64; GOAL_FEATURES],
) -> [f64; 2 * GOAL_FEATURES] {
    let mut features = [0.0; 2 * GOAL_FEATURES];
    features[..GOAL_FEATURES].copy_from_slice(own);
    features[GOAL_FEATURES..].copy_from_slice(theirs);
    features
}

/// The team's distance budget the choice plans against: `num_uavs ×` `distance_budget` (m per
/// UAV), or the scenario's `budget.distance` when that is 0; `INFINITY` when both are 0.
pub fn team_budget(world: &World, distance_budget: f64) -> f64 {
    let per_uav = match distance_budget {
        b if b > 0.0 => b,
        _ => world.scenario().budget.distance,
    };
    if per_uav > 0.0 {
        per_uav * world.num_uavs() as f64
    } else {
        f64::INFINITY
    }
}
