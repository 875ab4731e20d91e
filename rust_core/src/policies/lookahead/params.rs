use serde::{Deserialize, Serialize};

use crate::policies::grid::BaselineParams;
use crate::{Error, Result};

/// The parameters of the look-ahead planner ([`LookaheadTeam`](super::LookaheadTeam)). A plain
/// struct with documented defaults, like rapier's `IntegrationParameters`; from Python a dict of
/// the fields to change (`base` a dict of [`BaselineParams`] fields), unknown fields refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LookaheadParams {
    /// Rollouts per candidate goal at every choice: the anytime budget (the planner's CPU grows
    /// about linearly with it). 0 makes the planner exactly the informative greedy. Default 1
    /// (the full suite v2 in about an hour of the 2-core machine's CPU); valid 0..=1000.
    pub rollouts: usize,
    /// Candidate goals per UAV and choice, k: the informative greedy's k best goals for it (its
    /// own goal first). 1 leaves no choice (the informative greedy). Default 2; valid 1..=32.
    pub candidates: usize,
    /// Decision steps a rollout simulates at most; 0: until the distance budget is spent or the
    /// episode ends. Bounds a decision's work (without it a rollout of the 16-UAV suite v2
    /// entry runs to the end of the budget, and an episode takes many minutes). Default 40;
    /// valid 0..=1_000_000.
    pub horizon: u64,
    /// Distance budget per UAV the rollouts score against, m: a rollout scores the entropy the
    /// team removes until the whole team has flown `num_uavs ×` this (the leaderboard's
    /// headline), and once the real team has flown that much the planner acts as the informative
    /// greedy. 0: the scenario's `budget.distance`, or no budget when that is 0 too (rollouts
    /// then run to the horizon or the episode's end). Default 0; valid [0, 1e7].
    pub distance_budget: f64,
    /// Mixed into every rollout seed with the episode's seed and the decision's index: another
    /// value gives independent rollouts. Default 0; any value.
    #[serde(serialize_with = "crate::scenario::serialize_u64")]
    pub seed: u64,
    /// Whether the rollouts run on plain copies of the real world instead of imagined ones: the
    /// true hidden classes, every object where it is (the undiscovered ones met and found in a
    /// rollout as they would be), the world's generator reseeded per rollout (so that rollouts
    /// still differ where the world is random). An upper reference (`lookahead_privileged` on
    /// the leaderboard: an empirical ceiling), not a fair policy: it reads what the team cannot
    /// know. Default false (the fair planner); true or false.
    pub privileged: bool,
    /// The informative greedy's parameters (the base policy, in the real world and in every
    /// rollout). Default `BaselineParams::default()`.
    pub base: BaselineParams,
}

impl Default for LookaheadParams {
    fn default() -> Self {
        LookaheadParams {
            rollouts: 1,
            candidates: 2,
            horizon: 40,
            distance_budget: 0.0,
            seed: 0,
            privileged: false,
            base: BaselineParams::default(),
        }
    }
}

impl LookaheadParams {
    /// Every field within its documented range; the error names the field (`base.cell_size`).
    pub fn validate(&self) -> Result<()> {
        let counted = |name: &str, value: u64, lo: u64, hi: u64| {
            if (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(Error::param(
                    name,
                    format!("must be in {lo}..={hi}, got {value}"),
                ))
            }
        };
        counted("rollouts", self.rollouts as u64, 0, 1000)?;
        counted("candidates", self.candidates as u64, 1, 32)?;
        counted("horizon", self.horizon, 0, 1_000_000)?;
        if !(self.distance_budget.is_finite() && (0.0..=1e7).contains(&self.distance_budget)) {
            return Err(Error::param(
                "distance_budget",
                format!("must be in [0, 1e7], got {}", self.distance_budget),
            ));
        }
        self.base.validate().map_err(|e| match e {
            Error::InvalidParameter { field, message } => {
                Error::param(format!("base.{field}"), message)
            }
            other => other,
        })
    }
}
