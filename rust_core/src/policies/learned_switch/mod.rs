//! The learned switch rule over the informative greedy (`learned_switch` on the leaderboard): at
//! every re-plan event the UAVs choose in turn among the greedy's best goals, as the look-ahead
//! does, but each candidate's gain over the greedy's goal is predicted by a small network
//! trained on the look-ahead's rollout gains instead of simulated.
//!
//! Layering: `switch_network` (the predictor, [`SwitchNetwork`]), `params`
//! ([`LearnedSwitchParams`]) and the team
//! ([`LearnedSwitchTeam`]) that puts them over the greedy.

mod learned_switch_team;
mod params;
mod switch_network;
#[cfg(test)]
mod tests;

pub use learned_switch_team::{LearnedSwitchProgress, LearnedSwitchStats, LearnedSwitchTeam};
pub use params::LearnedSwitchParams;
pub use switch_network::{SwitchNetwork, MAX_HIDDEN, SWITCH_INPUTS};
