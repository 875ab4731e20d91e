use super::params::LookaheadParams;
use super::rollout::{rollout, Branch, RolloutLimits};
use super::switch_rule::PairedDifference;
use crate::interrupt::Poll;
use crate::policies::goal_features::{choice_features, goal_features, team_budget, GOAL_FEATURES};
use crate::policies::team_policy::TeamPolicy;
use crate::policies::{GreedyProgress, InformativeGreedyTeam};
use crate::world::{KnownGeometry, World};
use crate::Result;

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijective 64-bit mixer, for the
/// rollout seeds.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What the planner did in an episode (for the compute axis and the docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LookaheadStats {
    /// Re-plan events planned with rollouts.
    pub decisions: u64,
    /// UAV choices among two or more candidates.
    pub choices: u64,
    /// Choices that switched away from the informative greedy's goal.
    pub switches: u64,
    /// Rollouts simulated.
    pub rollouts: u64,
}

/// One choice the planner scored by its rollouts: a candidate goal against the informative
/// greedy's own (the training data of a learned switch rule).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoredChoice {
    /// The UAV choosing.
    pub uav: usize,
    /// The informative greedy's own goal for it (target index).
    pub greedy_goal: usize,
    /// The candidate goal (target index).
    pub candidate: usize,
    /// The greedy's own goal's [`goal_features`](crate::policies::goal_features), then the
    /// candidate's.
    pub features: [f64; 2 * GOAL_FEATURES],
    /// The candidate's mean gain over the greedy's goal across the decision's common rollouts,
    /// bits (entropy removed within the budget).
    pub gain: f64,
    /// The standard error of that mean, bits (0 for a single rollout).
    pub standard_error: f64,
}

/// The look-ahead search planner over the informative greedy (`lookahead` on the leaderboard;
/// a fair competitor: it knows what the team knows).
///
/// At every re-plan event of the [`InformativeGreedyTeam`] (a reading, a discovery, a loss, a
/// give-up) the live UAVs choose their goals in turn, in index order, the earlier choices fixed:
/// each among the greedy's `candidates` best goals for it ([`InformativeGreedyTeam`]'s ranking
/// given the earlier goals; the greedy's own goal first), the later UAVs taking the greedy's
/// goals given those. Each candidate is scored by `rollouts` simulations of the whole team on
/// imagined copies of the world (`World::imagined`: undiscovered objects parked out of reach,
/// hidden classes redrawn from the team's beliefs, never read from the world), flying the chosen
/// goals and then the greedy to the end of the distance budget or the `horizon`, scored by the
/// entropy removed within the budget. Every candidate of a decision is simulated with the same
/// rollout seeds (common random numbers), and a UAV leaves the greedy's goal only for a
/// candidate whose paired mean gain exceeds its standard error ([`PairedDifference`]), the best
/// such: the multi-agent rollout of Bertsekas (2019), never worse than its base policy up to the
/// noise of its estimates. Seeded (the episode seed, `seed` and the decision's index seed the
/// rollouts) and deterministic; `rollouts = 0` is exactly the informative greedy.
///
/// It plans centrally over the team's pooled knowledge (the union of what the UAVs learned),
/// which every UAV shares in the `central` communication mode. With
/// [`LookaheadParams::privileged`] its rollouts run on copies of the real world instead
/// (`lookahead_privileged`: an upper reference, not a fair policy).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(into = "LookaheadState", try_from = "LookaheadState")]
pub struct LookaheadTeam {
    params: LookaheadParams,
    base: InformativeGreedyTeam,
    seed: u64,
    stats: LookaheadStats,
    /// The imagined copies' fixed part for the last knowledge planned with (a cache).
    geometry: Option<KnownGeometry>,
    /// The choices scored since recording was turned on ([`record_choices`](Self::record_choices));
    /// `None`: not recording. Not part of a snapshot.
    recorded: Option<Vec<ScoredChoice>>,
}

/// What a [`LookaheadTeam`]'s snapshot holds: everything but the caches of the fixed geometry
/// (the grid, the distance fields and the imagined copies' geometry are rebuilt, the same) and
/// [`LookaheadParams::privileged`], which the batch snapshot carries in its tail (so that the
/// fair planner's snapshots keep the layout they had before the flag existed).
#[derive(serde::Serialize, serde::Deserialize)]
struct LookaheadState {
    params: StoredParams,
    num_uavs: usize,
    seed: u64,
    progress: LookaheadProgress,
}

/// [`LookaheadParams`] as a snapshot stores them: every field but `privileged`, in their order.
#[derive(serde::Serialize, serde::Deserialize)]
struct StoredParams {
    rollouts: usize,
    candidates: usize,
    horizon: u64,
    distance_budget: f64,
    seed: u64,
    base: crate::policies::BaselineParams,
}

impl From<LookaheadParams> for StoredParams {
    fn from(p: LookaheadParams) -> Self {
        StoredParams {
            rollouts: p.rollouts,
            candidates: p.candidates,
            horizon: p.horizon,
            distance_budget: p.distance_budget,
            seed: p.seed,
            base: p.base,
        }
    }
}

impl From<StoredParams> for LookaheadParams {
    /// The fair planner's parameters (`privileged` false; the batch snapshot's tail sets it).
    fn from(p: StoredParams) -> Self {
        LookaheadParams {
            rollouts: p.rollouts,
            candidates: p.candidates,
            horizon: p.horizon,
            distance_budget: p.distance_budget,
            seed: p.seed,
            privileged: false,
            base: p.base,
        }
    }
}

impl From<LookaheadTeam> for LookaheadState {
    fn from(team: LookaheadTeam) -> Self {
        LookaheadState {
            num_uavs: team.base.num_uavs(),
            seed: team.seed,
            progress: team.progress(),
            params: team.params.into(),
        }
    }
}

impl TryFrom<LookaheadState> for LookaheadTeam {
    type Error = crate::Error;

    fn try_from(state: LookaheadState) -> Result<Self> {
        let mut team = LookaheadTeam::new(state.num_uavs, state.seed, state.params.into())
            .map_err(|e| crate::Error::Snapshot(format!("a look-ahead team: {e}")))?;
        team.set_progress(state.progress);
        Ok(team)
    }
}

/// A [`LookaheadTeam`]'s [`TeamPolicy::Progress`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LookaheadProgress {
    base: GreedyProgress,
    stats: LookaheadStats,
}

impl LookaheadTeam {
    /// The planner for `num_uavs` UAVs, rollouts seeded from `seed` (and `params.seed`); refuses
    /// `params` out of their documented ranges.
    pub fn new(num_uavs: usize, seed: u64, params: LookaheadParams) -> Result<Self> {
        params.validate()?;
        let base = InformativeGreedyTeam::new(num_uavs, params.base.clone())?;
        Ok(LookaheadTeam {
            params,
            base,
            seed,
            stats: LookaheadStats::default(),
            geometry: None,
            recorded: None,
        })
    }

    /// Starts (`true`, with nothing recorded) or stops recording every choice the planner scores
    /// by rollouts ([`ScoredChoice`]).
    pub fn record_choices(&mut self, on: bool) {
        self.recorded = on.then(Vec::new);
    }

    /// The choices recorded since the last call (empty when not recording).
    pub fn take_choices(&mut self) -> Vec<ScoredChoice> {
        self.recorded
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Each UAV's goal target.
    pub fn goals(&self) -> &[Option<usize>] {
        self.base.goals()
    }

    /// What the planner did in this episode so far.
    pub fn stats(&self) -> LookaheadStats {
        self.stats
    }

    /// The parameters.
    pub fn params(&self) -> &LookaheadParams {
        &self.params
    }

    /// Makes the planner the privileged ceiling or the fair one ([`LookaheadParams::privileged`];
    /// for a snapshot's restore, which stores the flag apart).
    pub(crate) fn set_privileged(&mut self, privileged: bool) {
        self.params.privileged = privileged;
    }

    /// The episode's team seed (from [`TeamPolicy::reset`]).
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

/// The planner's parts a choice reads and updates, apart from the base team it chooses for.
struct Planner<'a> {
    params: &'a LookaheadParams,
    seed: u64,
    stats: &'a mut LookaheadStats,
    geometry: &'a mut Option<KnownGeometry>,
    recorded: &'a mut Option<Vec<ScoredChoice>>,
}

impl Planner<'_> {
    /// The rollouts' limits in `world` now; `None` when no rollout could score anything (the
    /// budget is spent, or no rollout is asked for).
    fn limits(&self, world: &World) -> Option<RolloutLimits> {
        let team_distance = team_budget(world, self.params.distance_budget);
        let horizon = match self.params.horizon {
            0 => u64::MAX,
            h => h,
        };
        let worth = self.params.rollouts > 0
            && self.params.candidates > 1
            && world.team_distance_flown() < team_distance;
        worth.then_some(RolloutLimits {
            horizon,
            team_distance,
        })
    }

    /// `goals` with every live UAV after `last` given the greedy's goal given the goals before
    /// it (the base policy's completion of a partial choice).
    fn completed(
        base: &mut InformativeGreedyTeam,
        world: &World,
        goals: &[Option<usize>],
        last: usize,
        poll: &mut Poll,
    ) -> Result<Vec<Option<usize>>> {
        let alive = world.alive();
        let mut goals = goals.to_vec();
        for uav in (last + 1..goals.len()).filter(|&u| alive[u]) {
            goals[uav] = base
                .ranked_goals(world, uav, &goals, 1, poll)?
                .first()
                .copied();
        }
        Ok(goals)
    }

    /// The scores of `goals` over the decision's common rollouts `seeds`.
    #[allow(clippy::too_many_arguments)]
    fn scores(
        &mut self,
        base: &InformativeGreedyTeam,
        world: &World,
        branch: Branch<'_>,
        goals: &[Option<usize>],
        seeds: &[u64],
        limits: RolloutLimits,
        poll: &mut Poll,
    ) -> Result<Vec<f64>> {
        self.stats.rollouts += seeds.len() as u64;
        seeds
            .iter()
            .map(|&seed| rollout(world, branch, base, goals, seed, limits, poll))
            .collect()
    }

    /// Chooses every UAV's goal (see [`LookaheadTeam`]) and sets them in `base`.
    fn choose(
        &mut self,
        base: &mut InformativeGreedyTeam,
        world: &World,
        poll: &mut Poll,
    ) -> Result<()> {
        let Some(limits) = self.limits(world) else {
            return base.choose_goals(world, poll);
        };
        let geometry = if self.params.privileged {
            None
        } else {
            let geometry = world.known_geometry(self.geometry.as_ref());
            *self.geometry = Some(geometry.clone());
            Some(geometry)
        };
        let branch = geometry
            .as_ref()
            .map_or(Branch::Privileged, Branch::Imagined);
        let decision = self.stats.decisions;
        let key = splitmix64(splitmix64(self.seed) ^ self.params.seed);
        let seeds: Vec<u64> = (0..self.params.rollouts as u64)
            .map(|m| splitmix64(splitmix64(key ^ decision) ^ m))
            .collect();
        let alive = world.alive();
        let mut goals: Vec<Option<usize>> = vec![None; base.num_uavs()];
        // The assignment the last choice settled on and its scores: the next UAV's base goal
        // completes it exactly, so its rollouts are not simulated again.
        let mut settled: Option<(Vec<Option<usize>>, Vec<f64>)> = None;
        for uav in (0..goals.len()).filter(|&u| alive[u]) {
            let candidates = base.ranked_goals(world, uav, &goals, self.params.candidates, poll)?;
            goals[uav] = candidates.first().copied();
            if candidates.len() < 2 {
                continue;
            }
            self.stats.choices += 1;
            let base_goals = Self::completed(base, world, &goals, uav, poll)?;
            let base_scores = match settled.take() {
                Some((assigned, scores)) if assigned == base_goals => scores,
                _ => self.scores(base, world, branch, &base_goals, &seeds, limits, poll)?,
            };
            let budget = limits.team_distance;
            let greedy_features = match self.recorded {
                Some(_) => Some(goal_features(
                    base,
                    world,
                    uav,
                    &goals,
                    candidates[0],
                    budget,
                    poll,
                )?),
                None => None,
            };
            let mut best: Option<(f64, Vec<Option<usize>>, Vec<f64>)> = None;
            for &candidate in &candidates[1..] {
                goals[uav] = Some(candidate);
                let assigned = Self::completed(base, world, &goals, uav, poll)?;
                let scores = self.scores(base, world, branch, &assigned, &seeds, limits, poll)?;
                let difference = PairedDifference::new(&scores, &base_scores);
                if let (Some(recorded), Some(own)) = (self.recorded.as_mut(), &greedy_features) {
                    let theirs = goal_features(base, world, uav, &goals, candidate, budget, poll)?;
                    recorded.push(ScoredChoice {
                        uav,
                        greedy_goal: candidates[0],
                        candidate,
                        features: choice_features(own, &theirs),
                        gain: difference.mean,
                        standard_error: difference.standard_error,
                    });
                }
                if difference.switches() && best.as_ref().is_none_or(|b| difference.mean > b.0) {
                    best = Some((difference.mean, assigned, scores));
                }
            }
            match best {
                Some((_, assigned, scores)) => {
                    goals[uav] = assigned[uav];
                    self.stats.switches += 1;
                    settled = Some((assigned, scores));
                }
                None => {
                    goals[uav] = candidates.first().copied();
                    settled = Some((base_goals, base_scores));
                }
            }
        }
        self.stats.decisions += 1;
        base.set_goals(goals);
        Ok(())
    }
}

impl TeamPolicy for LookaheadTeam {
    type Progress = LookaheadProgress;

    fn reset(&mut self, seed: u64) {
        self.seed = seed;
        self.base.reset(seed);
        self.stats = LookaheadStats::default();
    }

    fn decide(&mut self, world: &World, actions: &mut [[f64; 4]], poll: &mut Poll) -> Result<()> {
        let mut planner = Planner {
            params: &self.params,
            seed: self.seed,
            stats: &mut self.stats,
            geometry: &mut self.geometry,
            recorded: &mut self.recorded,
        };
        self.base
            .decide_choosing(world, actions, poll, &mut |base, world, poll| {
                planner.choose(base, world, poll)
            })
    }

    fn progress(&self) -> LookaheadProgress {
        LookaheadProgress {
            base: self.base.progress(),
            stats: self.stats,
        }
    }

    fn set_progress(&mut self, progress: LookaheadProgress) {
        // The known geometry stays (a cache of the fixed obstacles and the knowledge it fits).
        self.base.set_progress(progress.base);
        self.stats = progress.stats;
    }
}
