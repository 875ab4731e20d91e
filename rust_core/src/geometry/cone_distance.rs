use parry3d_f64::na::{Point3, Vector3};

/// The dimensions of a solid downward cone: apex at the sensor origin, axis along −z, half-angle
/// α (stored as `tan α`), cut by the plane `range` m below the apex (base radius `range · tan α`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DownwardCone {
    /// tan α of the half-angle α (unitless, > 0).
    pub tan_half_angle: f64,
    /// Depth of the base below the apex, m (> 0).
    pub range: f64,
}

/// Distance from the point (`r`, `z`) to the segment from (`ar`, `az`) to (`br`, `bz`) in a
/// plane, m, with the segment's nearest point.
fn segment_distance_2d(r: f64, z: f64, a: (f64, f64), b: (f64, f64)) -> (f64, (f64, f64)) {
    let (dr, dz) = (b.0 - a.0, b.1 - a.1);
    let t = (((r - a.0) * dr + (z - a.1) * dz) / (dr * dr + dz * dz)).clamp(0.0, 1.0);
    let nearest = (a.0 + t * dr, a.1 + t * dz);
    (norm_2d(r - nearest.0, z - nearest.1), nearest)
}

/// √(a² + b²) (no over/underflow guard, unlike `hypot`: world lengths are far from both).
fn norm_2d(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

impl DownwardCone {
    /// Distance, m, from `point` to the solid cone whose apex is at `apex` with its axis along
    /// the world's −z (a gimbal-stabilised sensor: the body's yaw turns the cone onto itself),
    /// and the cone's point nearest `point` (`point` itself when inside).
    ///
    /// Closed form: the cone is a solid of revolution about its axis, so the problem is the 2-D
    /// distance, in the half-plane through the axis and the point, from (r, z) — the point's
    /// distance r from the axis and height z above the apex — to the triangle with corners
    /// (0, 0) (apex), (R, −range) (base rim) and (0, −range) (base centre), R = range · tan α.
    /// Outside it, the nearest point lies on the slant side or on the base (the axis side is
    /// inside the solid), whichever the point is beyond.
    pub fn distance_to_point(&self, apex: &Point3<f64>, point: &Point3<f64>) -> (f64, Point3<f64>) {
        let offset = point - apex;
        let r = norm_2d(offset.x, offset.y);
        let Some((distance, (nearest_r, nearest_z))) = self.outside_in_plane(r, offset.z) else {
            return (0.0, *point);
        };
        // Back to 3-D: the nearest point is in the same half-plane (same bearing from the axis).
        let horizontal = if r > 0.0 {
            Vector3::new(offset.x / r, offset.y / r, 0.0) * nearest_r
        } else {
            Vector3::new(nearest_r, 0.0, 0.0)
        };
        (
            distance,
            apex + horizontal + Vector3::new(0.0, 0.0, nearest_z),
        )
    }

    /// The distance of [`distance_to_point`](Self::distance_to_point) alone, m (the same value,
    /// without building the nearest point: what an observation's ρ needs).
    #[inline]
    pub fn distance(&self, apex: &Point3<f64>, point: &Point3<f64>) -> f64 {
        let offset = point - apex;
        let r = norm_2d(offset.x, offset.y);
        self.outside_in_plane(r, offset.z).map_or(0.0, |(d, _)| d)
    }

    /// In the half-plane through the axis: the distance from (`r`, `z`) (m from the axis, m
    /// above the apex) to the cone's triangle with its nearest point, or `None` inside.
    #[inline]
    fn outside_in_plane(&self, r: f64, z: f64) -> Option<(f64, (f64, f64))> {
        let h = self.range;
        let rim = h * self.tan_half_angle;
        // The triangle is convex, so its nearest point lies on a side whose half-plane the point
        // is outside of: the base (z ≥ −h) or the slant (r ≤ −z · tan α); never the axis (r ≥ 0).
        let below_base = z < -h;
        let beside_slant = r > -z * self.tan_half_angle;
        Some(match (below_base, beside_slant) {
            (false, false) => return None,
            (true, false) => segment_distance_2d(r, z, (0.0, -h), (rim, -h)),
            (false, true) => segment_distance_2d(r, z, (0.0, 0.0), (rim, -h)),
            (true, true) => {
                let slant = segment_distance_2d(r, z, (0.0, 0.0), (rim, -h));
                let base = segment_distance_2d(r, z, (0.0, -h), (rim, -h));
                if base.0 < slant.0 {
                    base
                } else {
                    slant
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{planar_pose, Geometry};
    use proptest::prelude::*;

    #[test]
    fn hand_cases_inside_below_above_and_beside() {
        // α = 45°: tan = 1, range 10, rim radius 10.
        let cone = DownwardCone {
            tan_half_angle: 1.0,
            range: 10.0,
        };
        let apex = Point3::new(1.0, 2.0, 20.0);
        let at =
            |x: f64, y: f64, z: f64| cone.distance_to_point(&apex, &(apex + Vector3::new(x, y, z)));
        assert_eq!(at(0.0, 0.0, -5.0).0, 0.0);
        assert_eq!(at(3.0, 4.0, -5.0).0, 0.0);
        // Under the base disc: straight down distance.
        assert!((at(3.0, 0.0, -13.0).0 - 3.0).abs() < 1e-12);
        // Above the apex on the axis: the apex.
        let (d, nearest) = at(0.0, 0.0, 2.0);
        assert!((d - 2.0).abs() < 1e-12 && (nearest - apex).norm() < 1e-12);
        // Beside the slant at depth 5, r = 5 + 2: 2 / √2 from the side, nearest at r = 6, z = -6.
        let (d, nearest) = at(0.0, 7.0, -5.0);
        assert!((d - 2.0f64.sqrt()).abs() < 1e-12);
        assert!((nearest - (apex + Vector3::new(0.0, 6.0, -6.0))).norm() < 1e-12);
        // Beyond the rim, below the base: the rim.
        assert!((at(13.0, 0.0, -14.0).0 - 5.0).abs() < 1e-12);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        /// Against parry's point projection onto its (turned, shifted) cone shape placed at a
        /// random yaw: distances agree to 1e-9 m and so do the nearest points.
        #[test]
        fn matches_parry_point_projection(
            alpha in 0.05..1.5f64, range in 0.5..40.0f64,
            x in -40.0..40.0f64, y in -40.0..40.0f64, z in -60.0..20.0f64, yaw in -3.2..3.2f64,
        ) {
            let geometry = Geometry::downward_cone(alpha, range).unwrap();
            let body = planar_pose(&[3.0, -4.0, 25.0, yaw]);
            let point = Point3::new(3.0 + x, -4.0 + y, 25.0 + z);
            let parry = geometry.shape().project_point(&geometry.placed(&body), &point, true);
            let parry_distance = (parry.point - point).norm();
            let cone = DownwardCone { tan_half_angle: alpha.tan(), range };
            let (distance, nearest) = cone.distance_to_point(&Point3::from(body.translation.vector), &point);
            let scale = 1.0 + range + point.coords.norm();
            prop_assert!((distance - parry_distance).abs() < 1e-9 * scale, "{distance} vs parry {parry_distance}");
            prop_assert!((nearest - parry.point).norm() < 1e-7 * scale, "{nearest:?} vs parry {:?}", parry.point);
        }

        /// The distance-only form against the same parry projection.
        #[test]
        fn distance_alone_matches_parry_point_projection(
            alpha in 0.05..1.5f64, range in 0.5..40.0f64,
            x in -40.0..40.0f64, y in -40.0..40.0f64, z in -60.0..20.0f64, yaw in -3.2..3.2f64,
        ) {
            let geometry = Geometry::downward_cone(alpha, range).unwrap();
            let body = planar_pose(&[-7.0, 2.0, 18.0, yaw]);
            let point = Point3::new(-7.0 + x, 2.0 + y, 18.0 + z);
            let parry = geometry.shape().project_point(&geometry.placed(&body), &point, true);
            let parry_distance = if parry.is_inside { 0.0 } else { (parry.point - point).norm() };
            let cone = DownwardCone { tan_half_angle: alpha.tan(), range };
            let distance = cone.distance(&Point3::from(body.translation.vector), &point);
            let scale = 1.0 + range + point.coords.norm();
            prop_assert!((distance - parry_distance).abs() < 1e-9 * scale, "{distance} vs parry {parry_distance}");
        }
    }
}
