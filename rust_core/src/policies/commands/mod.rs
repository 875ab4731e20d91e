//! From a plan to the env's actions, shared by every policy: a planned reference (position,
//! velocity, acceleration) to a normalised command of the UAV's command kind, and a desired
//! velocity tracked by the flight module's first-order loop.

mod command_from_plan;
mod velocity_tracking;

pub use crate::flight::VELOCITY_TIME_CONSTANT;
pub use command_from_plan::command_from_plan;
pub use velocity_tracking::velocity_tracking_action;
