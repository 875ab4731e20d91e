use parry3d_f64::na::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The pose of a body at the planning configuration `q = [x, y, z, θ]`: translation `(x, y, z)`
/// and a rotation by the yaw θ about the world z axis (roll and pitch zero).
///
/// Sensors are gimbal-stabilised: the FOV is placed with this yaw-only pose both when the
/// planner evaluates ρ(q) and when the world senses, so the two always agree.
pub fn planar_pose(q: &[f64; 4]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(q[0], q[1], q[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[3]),
    )
}

/// World pose of a body (UAV, target, obstacle) of a scenario at a position and yaw.
pub(crate) fn pose_at(position: [f64; 3], yaw: f64) -> Isometry3<f64> {
    planar_pose(&[position[0], position[1], position[2], yaw])
}

/// Whether `pose` turns only about the world z axis, exactly (its rotation quaternion has no x
/// or y part: no roll, no pitch), as every [`planar_pose`] does. Then the pose maps the z axis
/// onto itself and vertical shapes stay vertical.
pub(crate) fn is_yaw_only(pose: &Isometry3<f64>) -> bool {
    let q = pose.rotation.quaternion();
    q.i == 0.0 && q.j == 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::na::Point3;

    #[test]
    fn planar_poses_are_yaw_only_and_tilted_ones_are_not() {
        for yaw in [0.0, 1.0, -2.5, std::f64::consts::PI, -std::f64::consts::PI] {
            let pose = planar_pose(&[1.0, 2.0, 3.0, yaw]);
            assert!(is_yaw_only(&pose));
            let z = pose.rotation * Vector3::z();
            assert_eq!(z, Vector3::z());
        }
        let tilted = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_euler_angles(1e-9, 0.0, 0.5),
        );
        assert!(!is_yaw_only(&tilted));
    }

    #[test]
    fn yaw_rotates_body_x_towards_world_y() {
        let pose = planar_pose(&[1.0, 2.0, 3.0, std::f64::consts::FRAC_PI_2]);
        let p = pose * Point3::new(1.0, 0.0, 0.0);
        assert!((p - Point3::new(1.0, 3.0, 3.0)).norm() < 1e-12);
    }
}
