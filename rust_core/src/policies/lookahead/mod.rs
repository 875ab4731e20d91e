//! The look-ahead search planner over the informative greedy (`lookahead` on the leaderboard):
//! at every re-plan event of the greedy the UAVs choose in turn among the greedy's best goals,
//! each candidate scored by simulating the whole team on imagined copies of the world (what the
//! team knows, hidden classes redrawn from its beliefs), the base policy's goal kept unless a
//! candidate beats it by more than the noise of the estimate.
//!
//! Layering: `params` (the budget, [`LookaheadParams`]), `switch_rule` (paired comparison over
//! common rollouts, [`PairedDifference`]), `rollout` (one simulated branch) and the team
//! ([`LookaheadTeam`]) that puts them together.

mod lookahead_team;
mod params;
mod rollout;
mod switch_rule;
#[cfg(test)]
pub(crate) mod tests;

pub use lookahead_team::{LookaheadProgress, LookaheadStats, LookaheadTeam, ScoredChoice};
pub use params::LookaheadParams;
pub use switch_rule::PairedDifference;
