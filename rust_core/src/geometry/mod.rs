//! Geometry of the world, all through parry (no hand-written distance code): placed shapes, the
//! planar pose of a configuration `q = [x, y, z, θ]`, distances with their gradients over `q`
//! (the APF planner's ρ and ζ, eq. (10)-(11)), line of sight, the workspace box and a broad
//! phase. One query per file.
//!
//! World frame: right-handed, z up, the ground is the workspace's lower z face.

mod broad_phase;
mod distance_gradient;
mod line_of_sight;
mod pose;
mod separation;
mod shape;
mod workspace;

pub use broad_phase::BroadPhase;
pub use distance_gradient::{carried_distance, CarriedDistance};
pub use line_of_sight::{segment_blocked, ObstacleSet};
pub use pose::planar_pose;
pub use separation::{separation, Separation};
pub use shape::Geometry;
pub use workspace::Workspace;

/// The math types of parry 0.25 (nalgebra 0.34), re-exported so callers need no other import.
pub use parry3d_f64::bounding_volume::Aabb;
pub use parry3d_f64::na::{Isometry3, Point3, UnitQuaternion, Vector3};
