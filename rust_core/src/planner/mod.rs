//! The paper's APF planner (Sec. III–IV): attractive (eq. (11)) and repulsive (eq. (10))
//! potentials, their sum and gradient (eq. (8)-(9)), high-level control (eq. (12)), the mode
//! planner (Fig. 2) and the minimum-escaping roadmap.
//!
//! Layering: the paper's equations on a [`PlanningSpace`] (a trait), so it imports no world (of
//! `flight` only the acceleration bound the vehicles share); the
//! world implements the space and the policies run the planner.

mod attractive;
mod escape_roadmap;
mod high_level_control;
mod mode_planner;
mod params;
mod path_shortcut;
mod planning_space;
mod potential;
mod repulsive;
mod value_zeroing;
#[cfg(test)]
mod wall_space;

pub use crate::flight::bound_acceleration;
pub use attractive::{
    attraction_scale, attractive_potential, attractive_potential_slope, attracts,
};
pub use escape_roadmap::{build_escape_roadmap, EscapeRoadmap};
pub use high_level_control::{high_level_reference, integrate_reference};
pub use mode_planner::{ModePlanner, PlannerInput, PlannerMode, PlannerOutput, PlanningVehicle};
pub use params::PlannerParams;
pub use path_shortcut::shortcut_path;
pub use planning_space::PlanningSpace;
pub use potential::{total_potential, DistanceSample, PotentialInputs, TargetTerm};
pub use repulsive::{repulsive_potential, repulsive_potential_slope, MIN_REPULSION_DISTANCE};
pub use value_zeroing::{value_is_zeroed, ValueZeroing};
