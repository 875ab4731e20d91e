use parry3d_f64::na::{Isometry3, Point3, Vector3};
use parry3d_f64::query::{closest_points, ClosestPoints};

use super::pose::planar_pose;
use super::shape::Geometry;
use crate::{Error, Result};

/// The distance between a shape carried by a UAV at configuration `q` and another shape, with
/// its gradient over `q = [x, y, z, θ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarriedDistance {
    /// Euclidean distance between the two shapes, m; 0 when they touch or overlap.
    pub distance: f64,
    /// `[∂d/∂x, ∂d/∂y, ∂d/∂z, ∂d/∂θ]` (unitless, unitless, unitless, m/rad); all zero when the
    /// shapes overlap (the distance is identically 0 there).
    pub gradient: [f64; 4],
    /// World-frame closest point on the carried shape (meaningless when overlapping).
    pub closest_on_carried: Point3<f64>,
    /// World-frame closest point on the other shape (meaningless when overlapping).
    pub closest_on_other: Point3<f64>,
}

/// Distance from the shape `carried` (fixed in the body frame of a UAV at `q`, placed with the
/// yaw-only pose [`planar_pose`]) to the shape `other` at `other_pose`, with its gradient over q.
///
/// This is the one function behind the planner's inputs: ρ_i(q) of eq. (11) (`carried` = the FOV,
/// `other` = target i: the distance to the C-target region, 0 inside it), ζ_l(q) of eq. (10)
/// (`carried` = the UAV body, `other` = obstacle l) and the UAV-UAV distance (`other` = another
/// UAV's body).
///
/// The distance and closest points come from parry's `closest_points`. For separated convex
/// shapes the gradient follows from the envelope theorem: with `n` the unit vector from the
/// closest point on `other` to the closest point `c` on `carried`, a translation δ of the body
/// changes the distance by `n·δ`, and a yaw rotation δθ about the body's vertical axis through
/// `p = (x, y, z)` moves `c` by `δθ · e_z × (c − p)`, so
/// `∂d/∂p = n` and `∂d/∂θ = n · (e_z × (c − p))` (analytic, no finite difference). For
/// yaw-symmetric carried shapes ([`Geometry::yaw_symmetric`]) the θ part is exactly zero.
/// `max_distance` (m) bounds the search: beyond it the distance is reported as `f64::INFINITY`
/// with a zero gradient, which lets callers skip far objects cheaply.
pub fn carried_distance(
    carried: &Geometry,
    q: &[f64; 4],
    other: &Geometry,
    other_pose: &Isometry3<f64>,
    max_distance: f64,
) -> Result<CarriedDistance> {
    let body = planar_pose(q);
    let carried_pose = carried.placed(&body);
    let other_placed = other.placed(other_pose);
    let points = closest_points(
        &carried_pose,
        carried.shape(),
        &other_placed,
        other.shape(),
        max_distance,
    )
    .map_err(|_| Error::param("shape", "parry has no distance query for this shape pair"))?;
    let (c_carried, c_other) = match points {
        ClosestPoints::Intersecting => {
            return Ok(CarriedDistance {
                distance: 0.0,
                gradient: [0.0; 4],
                closest_on_carried: carried_pose.translation.vector.into(),
                closest_on_other: other_placed.translation.vector.into(),
            })
        }
        ClosestPoints::Disjoint => {
            return Ok(CarriedDistance {
                distance: f64::INFINITY,
                gradient: [0.0; 4],
                closest_on_carried: carried_pose.translation.vector.into(),
                closest_on_other: other_placed.translation.vector.into(),
            })
        }
        ClosestPoints::WithinMargin(a, b) => (a, b),
    };
    let separation = c_carried - c_other;
    let distance = separation.norm();
    if distance == 0.0 {
        return Ok(CarriedDistance {
            distance: 0.0,
            gradient: [0.0; 4],
            closest_on_carried: c_carried,
            closest_on_other: c_other,
        });
    }
    let normal = separation / distance;
    let yaw_derivative = if carried.yaw_symmetric() {
        0.0
    } else {
        let lever = c_carried - Point3::new(q[0], q[1], q[2]);
        normal.dot(&Vector3::z().cross(&lever))
    };
    Ok(CarriedDistance {
        distance,
        gradient: [normal.x, normal.y, normal.z, yaw_derivative],
        closest_on_carried: c_carried,
        closest_on_other: c_other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::planar_pose;
    use proptest::prelude::*;

    fn fixed(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
        planar_pose(&[x, y, z, yaw])
    }

    fn distance_only(
        carried: &Geometry,
        q: &[f64; 4],
        other: &Geometry,
        pose: &Isometry3<f64>,
    ) -> f64 {
        carried_distance(carried, q, other, pose, f64::MAX)
            .unwrap()
            .distance
    }

    /// Central finite difference of the distance over each coordinate of q.
    fn numeric_gradient(
        carried: &Geometry,
        q: &[f64; 4],
        other: &Geometry,
        pose: &Isometry3<f64>,
    ) -> [f64; 4] {
        let h = 1e-6;
        let mut g = [0.0; 4];
        for k in 0..4 {
            let (mut plus, mut minus) = (*q, *q);
            plus[k] += h;
            minus[k] -= h;
            g[k] = (distance_only(carried, &plus, other, pose)
                - distance_only(carried, &minus, other, pose))
                / (2.0 * h);
        }
        g
    }

    #[test]
    fn ball_fov_to_ball_target_is_centre_distance_minus_radii() {
        let fov = Geometry::ball(2.0, Vector3::new(0.0, 0.0, -3.0)).unwrap();
        let target = Geometry::ball(0.5, Vector3::zeros()).unwrap();
        // FOV centre at (1, 2, 7); target centre at (7, 10, 7): 10 m apart (6-8-10 triangle).
        let d = carried_distance(
            &fov,
            &[1.0, 2.0, 10.0, 0.3],
            &target,
            &fixed(7.0, 10.0, 7.0, 0.0),
            f64::MAX,
        )
        .unwrap();
        assert!((d.distance - 7.5).abs() < 1e-12);
        let expected = [-0.6, -0.8, 0.0, 0.0];
        for (got, want) in d.gradient.iter().zip(expected) {
            assert!((got - want).abs() < 1e-12, "{:?}", d.gradient);
        }
    }

    #[test]
    fn overlapping_shapes_have_zero_distance_and_gradient() {
        let fov = Geometry::downward_cone(0.5, 10.0).unwrap();
        let target = Geometry::ball(0.5, Vector3::zeros()).unwrap();
        let d = carried_distance(
            &fov,
            &[0.0, 0.0, 5.0, 0.0],
            &target,
            &fixed(0.0, 0.0, 0.5, 0.0),
            f64::MAX,
        )
        .unwrap();
        assert_eq!(d.distance, 0.0);
        assert_eq!(d.gradient, [0.0; 4]);
    }

    #[test]
    fn far_shapes_beyond_max_distance_are_infinite() {
        let a = Geometry::ball(1.0, Vector3::zeros()).unwrap();
        let d = carried_distance(&a, &[0.0; 4], &a, &fixed(100.0, 0.0, 0.0, 0.0), 10.0).unwrap();
        assert!(d.distance.is_infinite());
    }

    fn check_gradient(
        carried: &Geometry,
        q: [f64; 4],
        other: &Geometry,
        pose: Isometry3<f64>,
    ) -> std::result::Result<(), TestCaseError> {
        let d = carried_distance(carried, &q, other, &pose, f64::MAX).unwrap();
        prop_assume!(d.distance > 1e-3);
        let numeric = numeric_gradient(carried, &q, other, &pose);
        for k in 0..4 {
            prop_assert!(
                (d.gradient[k] - numeric[k]).abs() < 1e-6,
                "component {k}: analytic {:?} numeric {:?} at q={q:?}",
                d.gradient,
                numeric
            );
        }
        Ok(())
    }

    fn config() -> impl Strategy<Value = [f64; 4]> {
        (-20.0..20.0f64, -20.0..20.0f64, 0.0..20.0f64, -3.0..3.0f64)
            .prop_map(|(x, y, z, t)| [x, y, z, t])
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn offset_box_fov_gradient_matches_finite_differences(q in config(), tx in -10.0..10.0f64, ty in -10.0..10.0f64) {
            // An off-axis box FOV has a genuine yaw derivative.
            let fov = Geometry::cuboid(Vector3::new(3.0, 1.0, 2.0), Vector3::new(2.0, 0.0, -4.0)).unwrap();
            let target = Geometry::ball(0.7, Vector3::zeros()).unwrap();
            check_gradient(&fov, q, &target, fixed(tx, ty, 0.7, 0.0))?;
        }

        #[test]
        fn body_ball_to_box_obstacle_gradient_matches_finite_differences(q in config(), yaw in -3.0..3.0f64) {
            let body = Geometry::ball(0.3, Vector3::zeros()).unwrap();
            let obstacle = Geometry::cuboid(Vector3::new(4.0, 1.0, 5.0), Vector3::zeros()).unwrap();
            check_gradient(&body, q, &obstacle, fixed(2.0, -1.0, 5.0, yaw))?;
        }

        #[test]
        fn body_ball_to_cylinder_and_capsule_gradients_match_finite_differences(q in config()) {
            let body = Geometry::ball(0.3, Vector3::zeros()).unwrap();
            let cylinder = Geometry::cylinder(1.5, 6.0).unwrap();
            check_gradient(&body, q, &cylinder, fixed(-3.0, 4.0, 6.0, 0.0))?;
            let capsule = Geometry::capsule(1.0, 3.0).unwrap();
            check_gradient(&body, q, &capsule, fixed(5.0, 5.0, 4.0, 0.0))?;
        }

        #[test]
        fn cone_fov_gradient_matches_finite_differences_and_has_no_yaw_part(q in config(), tx in -10.0..10.0f64, ty in -10.0..10.0f64) {
            let fov = Geometry::downward_cone(0.4, 8.0).unwrap();
            let target = Geometry::ball(0.5, Vector3::zeros()).unwrap();
            let pose = fixed(tx, ty, 0.5, 0.0);
            check_gradient(&fov, q, &target, pose)?;
            let d = carried_distance(&fov, &q, &target, &pose, f64::MAX).unwrap();
            prop_assert_eq!(d.gradient[3], 0.0);
        }
    }
}
