use parry3d_f64::na::{Isometry3, Point3};
use parry3d_f64::query::intersection_test;

use crate::geometry::{segment_blocked, Geometry, ObstacleSet};

/// Whether a UAV whose (gimbal-stabilised) body is at `body` can measure a target (DESIGN §4.4):
/// its placed FOV intersects the target's shape (parry `intersection_test`) **and** the line of
/// sight from the sensor origin (the body origin) to the target's centre crosses no obstacle of
/// `obstacles` (parry ray casts through each set's BVH).
pub fn measurable(
    fov: &Geometry,
    body: &Isometry3<f64>,
    target: &Geometry,
    target_pose: &Isometry3<f64>,
    obstacles: &[ObstacleSet<'_>],
) -> bool {
    let overlaps = intersection_test(
        &fov.placed(body),
        fov.shape(),
        &target.placed(target_pose),
        target.shape(),
    )
    .unwrap_or(false);
    if !overlaps {
        return false;
    }
    let origin = Point3::from(body.translation.vector);
    !segment_blocked(&origin, &target.center(target_pose), obstacles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{planar_pose, BroadPhase};
    use parry3d_f64::na::Vector3;

    /// A downward cone of half-angle α and range h at altitude h sees a ball of radius r resting
    /// with its centre on the ground (z = 0) iff the centre is within h·tan α + r horizontally:
    /// in the base plane the nearest point of the cone is the base rim (radius h·tan α).
    #[test]
    fn downward_cone_sees_a_ball_up_to_h_tan_alpha_plus_r() {
        let (alpha, h, r) = (0.5f64, 10.0, 0.7);
        let fov = Geometry::downward_cone(alpha, h).unwrap();
        let target = Geometry::ball(r, Vector3::zeros()).unwrap();
        let reach = h * alpha.tan() + r;
        let body = planar_pose(&[0.0, 0.0, h, 0.3]);
        for (direction, yaw) in [(0.0f64, 0.0), (1.0, 0.0), (2.5, 1.0)] {
            let at = |d: f64| planar_pose(&[d * direction.cos(), d * direction.sin(), 0.0, yaw]);
            assert!(measurable(&fov, &body, &target, &at(reach - 1e-6), &[]));
            assert!(!measurable(&fov, &body, &target, &at(reach + 1e-6), &[]));
        }
    }

    proptest::proptest! {
        /// The same law at random half-angles, altitudes, radii, bearings and yaws (margins
        /// relative to the size so that GJK's tolerance does not matter).
        #[test]
        fn cone_reach_law_holds_everywhere(
            alpha in 0.1..1.2f64, h in 1.0..30.0f64, r in 0.1..2.0f64,
            bearing in -3.1..3.1f64, yaw in -3.1..3.1f64,
        ) {
            let fov = Geometry::downward_cone(alpha, h).unwrap();
            let target = Geometry::ball(r, Vector3::zeros()).unwrap();
            let reach = h * alpha.tan() + r;
            let body = planar_pose(&[1.0, -2.0, h, yaw]);
            let margin = 1e-6 * (h + reach);
            let at = |d: f64| planar_pose(&[1.0 + d * bearing.cos(), -2.0 + d * bearing.sin(), 0.0, 0.0]);
            proptest::prop_assert!(measurable(&fov, &body, &target, &at(reach - margin), &[]));
            proptest::prop_assert!(!measurable(&fov, &body, &target, &at(reach + margin), &[]));
        }
    }

    #[test]
    fn a_wall_between_uav_and_target_blocks_the_measurement() {
        let fov = Geometry::downward_cone(0.6, 12.0).unwrap();
        let target = Geometry::ball(0.5, Vector3::zeros()).unwrap();
        let body = planar_pose(&[0.0, 0.0, 10.0, 0.0]);
        let target_pose = planar_pose(&[5.0, 0.0, 0.5, 0.0]);
        assert!(measurable(&fov, &body, &target, &target_pose, &[]));
        // A thin tall wall at x = 2.5 cuts the line from (0, 0, 10) to (5, 0, 0.5).
        let wall = vec![Geometry::cuboid(Vector3::new(0.05, 5.0, 6.0), Vector3::zeros()).unwrap()];
        let poses = vec![planar_pose(&[2.5, 0.0, 6.0, 0.0])];
        let phase = BroadPhase::new(vec![wall[0].aabb(&poses[0])]);
        let set = [ObstacleSet {
            shapes: &wall,
            poses: &poses,
            broad_phase: &phase,
        }];
        assert!(!measurable(&fov, &body, &target, &target_pose, &set));
        // The same wall moved aside (y = 20) no longer blocks.
        let poses_aside = vec![planar_pose(&[2.5, 20.0, 6.0, 0.0])];
        let phase_aside = BroadPhase::new(vec![wall[0].aabb(&poses_aside[0])]);
        let set_aside = [ObstacleSet {
            shapes: &wall,
            poses: &poses_aside,
            broad_phase: &phase_aside,
        }];
        assert!(measurable(&fov, &body, &target, &target_pose, &set_aside));
    }
}
