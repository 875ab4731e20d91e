//! Every reference policy, acting through the env's own action interface: the paper's APF
//! planner (every UAV plans alone from the team's shared knowledge, decentralised as in the
//! paper), the naive greedy, and the grid-planning baselines: the obstacle-aware informative
//! greedy (known obstacles only, a fair competitor), the look-ahead search planner over it
//! ([`LookaheadTeam`], a fair competitor), the learned switch rule over it ([`LearnedSwitchTeam`]:
//! the look-ahead's choice with each candidate's gain predicted, a fair competitor) and privileged joint routing ([`PrivilegedRoutingTeam`]:
//! knows everything from the start, **not** a fair competitor, and not an upper bound — its
//! routes are heuristic and other policies beat it on some seeds).
//!
//! Layering: [`commands`] (references and velocities to env actions) is the lowest; [`grid`]
//! (occupancy grids, distance fields, route search, the grid pilot) uses it; the team files use
//! both. Policies read a [`World`](crate::world::World) and the [`planner`](crate::planner); the
//! world and the planner never depend on policies (only [`batch`](crate::batch) runs them).

mod apf_team;
pub mod commands;
pub mod goal_features;
mod greedy;
pub mod grid;
mod informative_greedy;
pub mod learned_switch;
pub mod lookahead;
mod privileged_routing;
mod team_policy;

pub use apf_team::ApfTeam;
pub use commands::{
    action_from_plan, command_from_plan, velocity_tracking_action, VELOCITY_TIME_CONSTANT,
};
pub use greedy::greedy_actions;
pub use grid::BaselineParams;
pub use informative_greedy::{GreedyProgress, InformativeGreedyTeam};
pub use learned_switch::{
    LearnedSwitchParams, LearnedSwitchProgress, LearnedSwitchStats, LearnedSwitchTeam,
    SwitchNetwork,
};
pub use lookahead::{
    LookaheadParams, LookaheadProgress, LookaheadStats, LookaheadTeam, ScoredChoice,
};
pub use privileged_routing::{PrivilegedRoutingProgress, PrivilegedRoutingTeam};
pub use team_policy::TeamPolicy;
