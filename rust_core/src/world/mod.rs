//! The multi-UAV world and its step engine (docs/task.md, docs/environments.md): UAVs flying the flight module's
//! vehicles, fixed and moving obstacles, targets with hidden true classes, FOV sensing with
//! occlusion and dwell, shared beliefs with cached information values, collisions, discovery.
//!
//! One decision step ([`World::step`]) runs `decision_period / physics_dt` physics sub-steps;
//! each sub-step, in this order: (1) moving obstacles advance; (2) every live UAV integrates one
//! physics step (in index order, sharing the world's generator), and a UAV that has now flown
//! the scenario's distance budget leaves play; (3) collisions are detected and
//! the colliding UAVs disabled; (4) unknown objects within a live UAV's detection range are
//! discovered; (5) every live UAV's dwell timers advance and completed dwells produce readings.
//!
//! Layering: above `scenario`, `info`, `geometry`, `flight`, `planner` and `seeding`; never imports
//! `policies` or `batch` outside tests.

mod beliefs;
mod budget;
mod collision;
mod construction;
mod contact;
mod current_pose;
mod discovery;
mod dwell;
mod episode_totals;
mod events;
mod imagined;
mod knowledge;
mod knowledge_snapshot;
mod motion;
mod obstacles;
mod own_view;
mod planner_inputs;
mod planning_view;
mod radio;
mod records;
mod reward;
mod sensing;
mod snapshot;
mod snapshot_checks;
#[cfg(test)]
mod snapshot_forgery;
mod snapshot_install;
mod snapshot_state;
mod state;
mod status;
mod stepping;
mod targets;
mod team_knowledge;
mod uavs;

pub use crate::seeding::episode_rng;
pub use beliefs::SharedBeliefs;
pub use contact::CollisionWith;
pub use dwell::DwellTimer;
pub use episode_totals::EpisodeTotals;
pub use events::{Event, ObjectRef, StepOutcome};
pub(crate) use imagined::KnownGeometry;
pub use knowledge::{CommunicationStats, Record};
pub(crate) use knowledge_snapshot::WorldExtras;
pub use motion::ObstacleMotion;
pub use planning_view::PlanningView;
pub use reward::step_rewards;
pub use sensing::measurable;
pub use sensing::TargetView;
pub(crate) use snapshot::snapshot_scenario;
pub(crate) use snapshot_state::{WorldState, WorldStateRef};
pub use state::World;
pub use stepping::check_action_finite;

#[cfg(test)]
mod tests;
