use super::params::LearnedSwitchParams;
use crate::interrupt::Poll;
use crate::policies::goal_features::{choice_features, goal_features, team_budget};
use crate::policies::team_policy::TeamPolicy;
use crate::policies::{GreedyProgress, InformativeGreedyTeam};
use crate::world::World;
use crate::Result;

/// What the rule did in an episode.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LearnedSwitchStats {
    /// Re-plan events.
    pub decisions: u64,
    /// UAV choices among two or more candidates.
    pub choices: u64,
    /// Choices that switched away from the informative greedy's goal.
    pub switches: u64,
}

/// The learned switch rule over the informative greedy (`learned_switch` on the leaderboard; a
/// fair competitor: it knows what the team knows).
///
/// At every re-plan event of the [`InformativeGreedyTeam`] the live UAVs choose their goals in
/// turn, in index order, the earlier choices fixed, each among the greedy's `candidates` best
/// goals for it (the greedy's own first), as the [`LookaheadTeam`](crate::policies::LookaheadTeam)
/// does. Where the look-ahead simulates each candidate, this rule predicts its gain over the
/// greedy's goal with [`LearnedSwitchParams::network`] from the two goals'
/// [`goal_features`](crate::policies::goal_features), and a UAV leaves the greedy's goal for the
/// candidate of the highest predicted gain when that exceeds `margin`. The greedy's pilot flies
/// the goals. Deterministic; with the default network (no predicted gain) it is exactly the
/// informative greedy.
#[derive(Debug, Clone)]
pub struct LearnedSwitchTeam {
    params: LearnedSwitchParams,
    base: InformativeGreedyTeam,
    stats: LearnedSwitchStats,
}

/// A [`LearnedSwitchTeam`]'s [`TeamPolicy::Progress`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LearnedSwitchProgress {
    base: GreedyProgress,
    stats: LearnedSwitchStats,
}

impl LearnedSwitchTeam {
    /// The rule for `num_uavs` UAVs; refuses `params` out of their documented ranges.
    pub fn new(num_uavs: usize, params: LearnedSwitchParams) -> Result<Self> {
        params.validate()?;
        let base = InformativeGreedyTeam::new(num_uavs, params.base.clone())?;
        Ok(LearnedSwitchTeam {
            params,
            base,
            stats: LearnedSwitchStats::default(),
        })
    }

    /// Each UAV's goal target.
    pub fn goals(&self) -> &[Option<usize>] {
        self.base.goals()
    }

    /// What the rule did in this episode so far.
    pub fn stats(&self) -> LearnedSwitchStats {
        self.stats
    }

    /// The parameters.
    pub fn params(&self) -> &LearnedSwitchParams {
        &self.params
    }
}

/// Chooses every UAV's goal (see [`LearnedSwitchTeam`]) and sets them in `base`.
fn choose(
    params: &LearnedSwitchParams,
    stats: &mut LearnedSwitchStats,
    base: &mut InformativeGreedyTeam,
    world: &World,
    poll: &mut Poll,
) -> Result<()> {
    let alive = world.alive();
    let budget = team_budget(world, params.distance_budget);
    let mut goals: Vec<Option<usize>> = vec![None; base.num_uavs()];
    for uav in (0..goals.len()).filter(|&u| alive[u]) {
        let candidates = base.ranked_goals(world, uav, &goals, params.candidates, poll)?;
        goals[uav] = candidates.first().copied();
        if candidates.len() < 2 {
            continue;
        }
        stats.choices += 1;
        let own = goal_features(base, world, uav, &goals, candidates[0], budget, poll)?;
        let mut best: Option<(f64, usize)> = None;
        for &candidate in &candidates[1..] {
            let theirs = goal_features(base, world, uav, &goals, candidate, budget, poll)?;
            let gain = params.network.predict(&choice_features(&own, &theirs));
            if gain > params.margin && best.is_none_or(|(g, _)| gain > g) {
                best = Some((gain, candidate));
            }
        }
        if let Some((_, candidate)) = best {
            goals[uav] = Some(candidate);
            stats.switches += 1;
        }
    }
    stats.decisions += 1;
    base.set_goals(goals);
    Ok(())
}

impl TeamPolicy for LearnedSwitchTeam {
    type Progress = LearnedSwitchProgress;

    fn reset(&mut self, seed: u64) {
        self.base.reset(seed);
        self.stats = LearnedSwitchStats::default();
    }

    fn decide(&mut self, world: &World, actions: &mut [[f64; 4]], poll: &mut Poll) -> Result<()> {
        let (params, stats) = (&self.params, &mut self.stats);
        self.base
            .decide_choosing(world, actions, poll, &mut |base, world, poll| {
                choose(params, stats, base, world, poll)
            })
    }

    fn progress(&self) -> LearnedSwitchProgress {
        LearnedSwitchProgress {
            base: self.base.progress(),
            stats: self.stats,
        }
    }

    fn set_progress(&mut self, progress: LearnedSwitchProgress) {
        self.base.set_progress(progress.base);
        self.stats = progress.stats;
    }
}
