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

/// Wraps an angle to (-π, π] (the convention for θ, DESIGN §3).
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = angle.rem_euclid(TAU);
    if wrapped > PI {
        wrapped - TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::na::Point3;

    #[test]
    fn yaw_rotates_body_x_towards_world_y() {
        let pose = planar_pose(&[1.0, 2.0, 3.0, std::f64::consts::FRAC_PI_2]);
        let p = pose * Point3::new(1.0, 0.0, 0.0);
        assert!((p - Point3::new(1.0, 3.0, 3.0)).norm() < 1e-12);
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 - 4.0 * PI) - 0.5).abs() < 1e-12);
    }
}
