//! The grid planning that the informative greedy and privileged routing share: a 3-D occupancy grid of
//! the fixed obstacles, distance fields over it (shortest paths), per-target measuring cells and
//! fields, privileged routing's route search, and the pilot that flies a grid path while avoiding other
//! UAVs and moving obstacles locally.
//!
//! Layering: uses [`commands`](super::commands) and the world; the team files above use it.

mod distance_field;
mod grid_pilot;
mod occupancy_grid;
mod params;
mod route_search;
mod target_fields;

pub use distance_field::DistanceField;
pub use grid_pilot::{GridPilot, PilotProgress};
pub use occupancy_grid::OccupancyGrid;
pub use params::BaselineParams;
pub use route_search::RouteProblem;
pub use target_fields::{TargetFields, TargetGoal, TRACKING_MARGIN};
