//! Geometry of the world, through parry: placed shapes, the planar pose of a configuration
//! `q = [x, y, z, θ]`, distances with their gradients over `q` (the APF planner's ρ and ζ,
//! eq. (10)-(11)), gradient-free separations for observations, line of sight, the workspace box
//! and a broad phase. One query per file. The one hand-written distance is the closed form from
//! a point to a downward cone FOV (a 2-D problem in the plane of the axis and the point), on the
//! observation hot path; its tests hold it to parry's point projection.
//!
//! World frame: right-handed, z up, the ground is the workspace's lower z face.
//!
//! Layering: the bottom of the engine with `info`: imports nothing of the crate; everything above
//! may use it.

mod broad_phase;
mod cone_distance;
mod distance_gradient;
mod line_of_sight;
mod pose;
mod separation;
mod shape;
mod workspace;

pub use broad_phase::BroadPhase;
pub use cone_distance::DownwardCone;
pub use distance_gradient::{carried_distance, CarriedDistance};
pub use line_of_sight::{segment_blocked, ObstacleSet};
pub use pose::planar_pose;
pub(crate) use pose::pose_at;
pub(crate) use separation::DistancesFrom;
pub use separation::{separation, separation_distance, Separation};
pub use shape::Geometry;
pub use workspace::Workspace;

/// The math types of parry 0.25 (nalgebra 0.34), re-exported so callers need no other import.
pub use parry3d_f64::bounding_volume::Aabb;
pub use parry3d_f64::na::{Isometry3, Point3, UnitQuaternion, Vector3};
