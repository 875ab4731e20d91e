use parry3d_f64::na::{Isometry3, Point3, Vector3};
use parry3d_f64::query::{closest_points, ClosestPoints};

use super::cone_distance::DownwardCone;
use super::pose::is_yaw_only;
use super::shape::Geometry;

/// How far apart two placed shapes are: the distance and the vector between their closest
/// points. No gradient (see [`carried_distance`](super::carried_distance) for that).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// Euclidean distance between the shapes, m; 0 when they touch or overlap,
    /// `f64::INFINITY` beyond the query's `max_distance`.
    pub distance: f64,
    /// World-frame vector from the closest point on the first shape to the closest point on
    /// the second, m (its norm is `distance`); zero when they touch, overlap or are too far.
    pub towards: Vector3<f64>,
}

impl Separation {
    const TOUCHING: Separation = Separation {
        distance: 0.0,
        towards: Vector3::new(0.0, 0.0, 0.0),
    };
    const FAR: Separation = Separation {
        distance: f64::INFINITY,
        towards: Vector3::new(0.0, 0.0, 0.0),
    };
}

/// The separation of a ball of `radius` m whose centre is `gap` m from the nearest point of
/// another shape, `to_nearest` being the vector from the centre to that point (`inside`: the
/// centre is in the shape), as seen from the ball.
fn ball_separation(
    inside: bool,
    to_nearest: Vector3<f64>,
    gap: f64,
    radius: f64,
    max_distance: f64,
) -> Separation {
    let distance = gap - radius;
    if inside || distance <= 0.0 {
        return Separation::TOUCHING;
    }
    if distance > max_distance {
        return Separation::FAR;
    }
    Separation {
        distance,
        towards: to_nearest * (distance / gap),
    }
}

/// Distance from the ball of `radius` m centred at the world point `center` to the solid shape
/// `other` carried by a body at `other_body`, as seen from the ball (`towards` points from the
/// ball's closest point to `other`'s).
///
/// Exact for any convex `other`: the point of `other` nearest the ball is the projection `p` of
/// its centre `c`, so the distance is `max(0, |p − c| − radius)` and the ball's closest point
/// lies on the segment from `c` to `p`. The projection is the closed form of a downward cone FOV
/// ([`DownwardCone::distance_to_point`](super::DownwardCone::distance_to_point), apex at the
/// body origin) when `other` is one on a body that only yaws, else parry's point projection
/// (solid): one projection instead of the pair query of parry's `closest_points`.
fn ball_to_shape(
    center: &Point3<f64>,
    radius: f64,
    other: &Geometry,
    other_body: &Isometry3<f64>,
    max_distance: f64,
) -> Separation {
    if let (Some(cone), true) = (other.downward_cone_dimensions(), is_yaw_only(other_body)) {
        let apex = Point3::from(other_body.translation.vector);
        let (gap, nearest) = cone.distance_to_point(&apex, center);
        return ball_separation(gap == 0.0, nearest - center, gap, radius, max_distance);
    }
    let projection = other
        .shape()
        .project_point(&other.placed(other_body), center, true);
    let to_projection = projection.point - center;
    let gap = to_projection.norm();
    ball_separation(
        projection.is_inside,
        to_projection,
        gap,
        radius,
        max_distance,
    )
}

/// Distance between `shape` carried by a body at `body` and `other` carried by a body at
/// `other_body` (both convex), m, with the vector between their closest points; beyond
/// `max_distance` m it is `INFINITY`. `None` when parry has no query for the pair.
///
/// When either shape is a ball (the usual UAV body and target) this is one projection of the
/// ball's centre onto the other shape — the closed form for a downward cone FOV on a body that
/// only yaws ([`DownwardCone`](super::DownwardCone)), parry's point projection otherwise — and
/// otherwise parry's `closest_points`. The observation's ρ and obstacle vectors use it with the
/// pose the world already holds (no trigonometry per query).
pub fn separation(
    shape: &Geometry,
    body: &Isometry3<f64>,
    other: &Geometry,
    other_body: &Isometry3<f64>,
    max_distance: f64,
) -> Option<Separation> {
    if let Some(radius) = other.ball_radius() {
        let center = other.center_at(other_body);
        let seen_from_other = ball_to_shape(&center, radius, shape, body, max_distance);
        return Some(Separation {
            distance: seen_from_other.distance,
            towards: -seen_from_other.towards,
        });
    }
    if let Some(radius) = shape.ball_radius() {
        let center = shape.center_at(body);
        return Some(ball_to_shape(
            &center,
            radius,
            other,
            other_body,
            max_distance,
        ));
    }
    let points = closest_points(
        &shape.placed(body),
        shape.shape(),
        &other.placed(other_body),
        other.shape(),
        max_distance,
    )
    .ok()?;
    Some(match points {
        ClosestPoints::Intersecting => Separation::TOUCHING,
        ClosestPoints::Disjoint => Separation::FAR,
        ClosestPoints::WithinMargin(a, b) => Separation {
            distance: (b - a).norm(),
            towards: b - a,
        },
    })
}

/// The distance alone of [`separation`], m (the same value; `INFINITY` beyond `max_distance`),
/// `None` when parry has no query for the pair. A ball `other` seen by a downward cone FOV on a
/// body that only yaws (an observation's ρ) takes the cone's distance-only closed form, skipping
/// the closest points.
pub fn separation_distance(
    shape: &Geometry,
    body: &Isometry3<f64>,
    other: &Geometry,
    other_body: &Isometry3<f64>,
    max_distance: f64,
) -> Option<f64> {
    DistancesFrom::new(shape, body).to(other, other_body, max_distance)
}

/// [`separation_distance`] from one shape at one pose to many others (an observation's ρ to
/// every target): what depends on the first shape alone (whether it is a downward cone on a
/// body that only yaws, and the cone's apex) is found once. The same operations per pair, so
/// the same values.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DistancesFrom<'a> {
    shape: &'a Geometry,
    body: &'a Isometry3<f64>,
    /// The cone and its apex when the closed form applies to a ball.
    cone: Option<(&'a DownwardCone, Point3<f64>)>,
}

impl<'a> DistancesFrom<'a> {
    /// Distances from `shape` carried by a body at `body`.
    pub(crate) fn new(shape: &'a Geometry, body: &'a Isometry3<f64>) -> Self {
        let cone = shape
            .downward_cone_dimensions()
            .filter(|_| is_yaw_only(body))
            .map(|cone| (cone, Point3::from(body.translation.vector)));
        DistancesFrom { shape, body, cone }
    }

    /// [`separation_distance`] to `other` at `other_body`.
    #[inline]
    pub(crate) fn to(
        &self,
        other: &Geometry,
        other_body: &Isometry3<f64>,
        max_distance: f64,
    ) -> Option<f64> {
        if let (Some(radius), Some((cone, apex))) = (other.ball_radius(), &self.cone) {
            let gap = cone.distance(apex, &other.center_at(other_body));
            // As `ball_separation`: touching when inside or within the radius, far beyond the
            // limit.
            let distance = gap - radius;
            return Some(if gap == 0.0 || distance <= 0.0 {
                0.0
            } else if distance > max_distance {
                f64::INFINITY
            } else {
                distance
            });
        }
        separation(self.shape, self.body, other, other_body, max_distance).map(|s| s.distance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::planar_pose;
    use parry3d_f64::query::details::distance_support_map_support_map;
    use parry3d_f64::shape::{Ball, Cone, Cuboid, Cylinder, SupportMap};
    use proptest::prelude::*;

    /// parry's own pair query on the same shapes (the reference the fast path must match).
    fn parry_pair(
        a: &Geometry,
        a_body: &Isometry3<f64>,
        b: &Geometry,
        b_body: &Isometry3<f64>,
    ) -> (f64, Vector3<f64>) {
        match closest_points(
            &a.placed(a_body),
            a.shape(),
            &b.placed(b_body),
            b.shape(),
            f64::MAX,
        )
        .unwrap()
        {
            ClosestPoints::WithinMargin(p, q) => ((q - p).norm(), q - p),
            _ => (0.0, Vector3::zeros()),
        }
    }

    fn support_map(geometry: &Geometry) -> &dyn SupportMap {
        let shape = geometry.shape();
        if let Some(s) = shape.as_shape::<Ball>() {
            return s;
        }
        if let Some(s) = shape.as_shape::<Cuboid>() {
            return s;
        }
        if let Some(s) = shape.as_shape::<Cylinder>() {
            return s;
        }
        shape.as_shape::<Cone>().expect("a test shape")
    }

    /// GJK on the two support maps: an algorithm independent of point projection.
    fn gjk_distance(
        a: &Geometry,
        a_body: &Isometry3<f64>,
        b: &Geometry,
        b_body: &Isometry3<f64>,
    ) -> f64 {
        let pos12 = a.placed(a_body).inv_mul(&b.placed(b_body));
        distance_support_map_support_map(&pos12, support_map(a), support_map(b))
    }

    fn check(
        a: &Geometry,
        a_body: Isometry3<f64>,
        b: &Geometry,
        b_body: Isometry3<f64>,
    ) -> std::result::Result<(), TestCaseError> {
        let fast = separation(a, &a_body, b, &b_body, f64::MAX).unwrap();
        let (distance, towards) = parry_pair(a, &a_body, b, &b_body);
        prop_assert!(
            (fast.distance - distance).abs() < 1e-9,
            "{} vs parry {}",
            fast.distance,
            distance
        );
        prop_assert!(
            (fast.towards - towards).norm() < 1e-9,
            "{:?} vs parry {:?}",
            fast.towards,
            towards
        );
        let alone = separation_distance(a, &a_body, b, &b_body, f64::MAX).unwrap();
        prop_assert!(
            (alone - distance).abs() < 1e-9,
            "distance alone {} vs parry {}",
            alone,
            distance
        );
        let gjk = gjk_distance(a, &a_body, b, &b_body);
        // GJK stops at a tolerance of its own (curved shapes converge slowly): 1e-5 relative.
        prop_assert!(
            (fast.distance - gjk).abs() <= 1e-5 * (1.0 + gjk),
            "{} vs GJK {}",
            fast.distance,
            gjk
        );
        Ok(())
    }

    fn pose() -> impl Strategy<Value = Isometry3<f64>> {
        (-15.0..15.0f64, -15.0..15.0f64, 0.0..20.0f64, -3.2..3.2f64)
            .prop_map(|(x, y, z, t)| planar_pose(&[x, y, z, t]))
    }

    #[test]
    fn balls_are_centre_distance_minus_radii_and_far_ones_are_infinite() {
        let a = Geometry::ball(1.0, Vector3::new(0.0, 0.0, -2.0)).unwrap();
        let b = Geometry::ball(0.5, Vector3::zeros()).unwrap();
        // Centres (0, 0, 8) and (3, 4, 8): 5 m apart.
        let s = separation(
            &a,
            &planar_pose(&[0.0, 0.0, 10.0, 1.0]),
            &b,
            &planar_pose(&[3.0, 4.0, 8.0, 0.0]),
            f64::MAX,
        )
        .unwrap();
        assert!((s.distance - 3.5).abs() < 1e-12);
        assert!((s.towards - Vector3::new(2.1, 2.8, 0.0)).norm() < 1e-12);
        let far = separation(
            &a,
            &planar_pose(&[0.0, 0.0, 10.0, 1.0]),
            &b,
            &planar_pose(&[3.0, 4.0, 8.0, 0.0]),
            3.0,
        )
        .unwrap();
        assert_eq!(far.distance, f64::INFINITY);
    }

    #[test]
    fn overlapping_shapes_touch() {
        let cone = Geometry::downward_cone(0.5, 10.0).unwrap();
        let ball = Geometry::ball(0.5, Vector3::zeros()).unwrap();
        let s = separation(
            &cone,
            &planar_pose(&[0.0, 0.0, 5.0, 0.0]),
            &ball,
            &planar_pose(&[0.5, 0.0, 0.5, 0.0]),
            f64::MAX,
        )
        .unwrap();
        assert_eq!(s, Separation::TOUCHING);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        #[test]
        fn cone_fov_to_ball_target_matches_parry(alpha in 0.1..1.3f64, range in 1.0..30.0f64, r in 0.1..2.0f64, a in pose(), b in pose()) {
            let fov = Geometry::downward_cone(alpha, range).unwrap();
            let target = Geometry::ball(r, Vector3::zeros()).unwrap();
            check(&fov, a, &target, b)?;
        }

        #[test]
        fn ball_body_to_box_cylinder_and_ball_obstacles_matches_parry(
            r in 0.1..1.0f64, hx in 0.2..5.0f64, hy in 0.2..5.0f64, hz in 0.2..8.0f64, a in pose(), b in pose(),
        ) {
            let body = Geometry::ball(r, Vector3::zeros()).unwrap();
            for obstacle in [
                Geometry::cuboid(Vector3::new(hx, hy, hz), Vector3::zeros()).unwrap(),
                Geometry::cylinder(hx, hz).unwrap(),
                Geometry::ball(hy, Vector3::zeros()).unwrap(),
            ] {
                check(&body, a, &obstacle, b)?;
            }
        }

        #[test]
        fn non_ball_pairs_fall_back_to_parry(hx in 0.2..5.0f64, alpha in 0.1..1.3f64, a in pose(), b in pose()) {
            let fov = Geometry::downward_cone(alpha, 10.0).unwrap();
            let box_target = Geometry::cuboid(Vector3::new(hx, 1.0, 0.5), Vector3::zeros()).unwrap();
            check(&fov, a, &box_target, b)?;
        }
    }
}
