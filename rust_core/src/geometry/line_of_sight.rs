use parry3d_f64::na::{Isometry3, Point3};
use parry3d_f64::query::Ray;

use super::broad_phase::BroadPhase;
use super::shape::Geometry;

/// A set of placed shapes (obstacles, or targets) with their broad phase, for line-of-sight,
/// collision and discovery queries.
pub struct ObstacleSet<'a> {
    /// The shapes, each in its body's frame.
    pub shapes: &'a [Geometry],
    /// World pose of the body carrying each shape.
    pub poses: &'a [Isometry3<f64>],
    /// The broad phase over the placed shapes' bounding boxes (same indices).
    pub broad_phase: &'a BroadPhase,
}

/// Whether the segment from `from` to `to` crosses any obstacle of the sets (a parry ray cast
/// through each set's BVH, solid shapes: a segment starting inside an obstacle is blocked).
/// The segment's end point itself may touch an obstacle without counting as blocked (a target
/// resting against a wall stays visible), which is what the tolerance of 1e-9 m is for.
pub fn segment_blocked(from: &Point3<f64>, to: &Point3<f64>, sets: &[ObstacleSet<'_>]) -> bool {
    let direction = to - from;
    let length = direction.norm();
    if length == 0.0 {
        return false;
    }
    let ray = Ray::new(*from, direction / length);
    let max_toi = length - 1e-9;
    sets.iter().any(|set| {
        set.broad_phase.any_ray_hit(&ray, max_toi, |index, best| {
            let shape = &set.shapes[index];
            shape
                .shape()
                .cast_ray(&shape.placed(&set.poses[index]), &ray, best, true)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::na::Vector3;

    #[test]
    fn a_wall_between_the_points_blocks_and_one_beside_does_not() {
        let wall = Geometry::cuboid(Vector3::new(0.1, 5.0, 5.0), Vector3::zeros()).unwrap();
        let shapes = vec![wall];
        let poses = vec![Isometry3::translation(5.0, 0.0, 0.0)];
        let phase = BroadPhase::new(vec![shapes[0].aabb(&poses[0])]);
        let set = [ObstacleSet {
            shapes: &shapes,
            poses: &poses,
            broad_phase: &phase,
        }];
        assert!(segment_blocked(
            &Point3::new(0.0, 0.0, 1.0),
            &Point3::new(10.0, 0.0, 1.0),
            &set
        ));
        // Beside the wall (y = 6 > 5): clear. Stopping before it: clear.
        assert!(!segment_blocked(
            &Point3::new(0.0, 6.0, 1.0),
            &Point3::new(10.0, 6.0, 1.0),
            &set
        ));
        assert!(!segment_blocked(
            &Point3::new(0.0, 0.0, 1.0),
            &Point3::new(4.8, 0.0, 1.0),
            &set
        ));
    }
}
