//! From a plan to the env's actions, shared by every policy: a planned reference (position,
//! velocity, acceleration) and a desired velocity tracked by the flight module's first-order
//! loop, each to a normalised action in the UAV's action head (a command of its kind, or the
//! desired velocity for the `tracked_velocity` head).

mod command_from_plan;
mod velocity_tracking;

pub use crate::flight::VELOCITY_TIME_CONSTANT;
pub use command_from_plan::{action_from_plan, command_from_plan};
pub use velocity_tracking::velocity_tracking_action;
