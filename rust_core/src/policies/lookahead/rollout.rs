use crate::interrupt::Poll;
use crate::policies::{InformativeGreedyTeam, TeamPolicy};
use crate::world::{KnownGeometry, StepOutcome, World};
use crate::Result;

/// How far a rollout simulates and what it scores.
#[derive(Debug, Clone, Copy)]
pub(super) struct RolloutLimits {
    /// Decision steps at most (`u64::MAX`: no limit).
    pub(super) horizon: u64,
    /// Team distance (m, summed over the UAVs, counted from the episode's start) past which
    /// nothing more counts (`INFINITY`: no budget).
    pub(super) team_distance: f64,
}

/// What a rollout's copy of the world holds.
#[derive(Debug, Clone, Copy)]
pub(super) enum Branch<'a> {
    /// Only what the team knows ([`World::imagined`] over this geometry: undiscovered objects
    /// parked, hidden classes redrawn from the team's beliefs): the fair planner.
    Imagined(&'a KnownGeometry),
    /// The world as it is ([`World::reseeded`]: true hidden classes, every object where it is):
    /// the privileged ceiling.
    Privileged,
}

/// One simulated branch: a copy of `world` (`branch`'s, its generator seeded by `seed`; the
/// fair planner's holds only what the team knows, hidden classes redrawn from its beliefs) in which the
/// team flies `goals` until the informative greedy (a copy of `base`, its caches shared) would
/// choose again, and the greedy from then on. The score: the entropy removed (bits) from now to
/// the last step within `limits` (the headline metric's "removed within the budget"), or to the
/// moment nothing is left to fly to. `poll` counts every UAV's physics sub-steps.
pub(super) fn rollout(
    world: &World,
    branch: Branch<'_>,
    base: &InformativeGreedyTeam,
    goals: &[Option<usize>],
    seed: u64,
    limits: RolloutLimits,
    poll: &mut Poll,
) -> Result<f64> {
    let mut copy = match branch {
        Branch::Imagined(geometry) => world.imagined(geometry, seed)?,
        Branch::Privileged => world.reseeded(seed),
    };
    let mut team = base.clone();
    team.commit_goals(&copy, goals.to_vec())?;
    let start = copy.total_entropy();
    let work = copy.num_uavs() * copy.substeps_per_step() as usize;
    let mut actions = vec![[0.0; 4]; copy.num_uavs()];
    let mut outcome = StepOutcome::default();
    let mut removed = 0.0;
    for _ in 0..limits.horizon {
        // No goal anywhere: nothing more can be learnt in a copy (nothing is left to discover).
        if copy.is_done() || team.goals().iter().all(Option::is_none) {
            break;
        }
        team.decide(&copy, &mut actions, poll)?;
        copy.step_into(&actions, &mut outcome)?;
        poll.work(work)?;
        if copy.team_distance_flown() > limits.team_distance {
            break;
        }
        removed = start - copy.total_entropy();
    }
    Ok(removed)
}
