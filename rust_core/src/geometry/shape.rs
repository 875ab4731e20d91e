use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::na::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::{ConvexPolyhedron, Shape, SharedShape};

use super::cone_distance::DownwardCone;
use super::pose::is_yaw_only;
use crate::{Error, Result};

/// A convex parry shape with its fixed offset (`local`) in the frame of the body that carries
/// it. parry's cylinders, capsules and cones are built around the y axis; the constructors here
/// turn them so that their axis is the body's z axis (vertical), which is how scenarios state them.
///
/// Cloning is cheap (the shape is shared).
#[derive(Clone)]
pub struct Geometry {
    shape: SharedShape,
    local: Isometry3<f64>,
    yaw_symmetric: bool,
    /// For yaw-symmetric shapes: the bounding box with the body at the origin, unrotated. Turning
    /// the body about z leaves it unchanged, so placed boxes are this box translated (saves the
    /// support-map queries parry needs for cones and cylinders, on the hot path of sensing).
    symmetric_aabb: Option<Aabb>,
    /// The radius, m, when the shape is a ball (its centre is `local`'s translation).
    ball_radius: Option<f64>,
    /// The dimensions when the shape is a [`downward_cone`](Self::downward_cone) FOV.
    downward_cone: Option<DownwardCone>,
}

impl std::fmt::Debug for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Geometry")
            .field("shape_type", &self.shape.shape_type())
            .field("local", &self.local)
            .field("yaw_symmetric", &self.yaw_symmetric)
            .finish()
    }
}

/// Rotation taking parry's y axis to the body's z axis.
fn y_to_z() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
}

fn offset(offset: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(offset), UnitQuaternion::identity())
}

fn positive(field: &str, value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        return Err(Error::param(
            field,
            format!("must be finite and > 0, got {value}"),
        ));
    }
    Ok(())
}

impl Geometry {
    fn new(shape: SharedShape, local: Isometry3<f64>, yaw_symmetric: bool) -> Self {
        let symmetric_aabb = yaw_symmetric.then(|| shape.compute_aabb(&local));
        let ball_radius = shape.as_ball().map(|b| b.radius);
        Geometry {
            shape,
            local,
            yaw_symmetric,
            symmetric_aabb,
            ball_radius,
            downward_cone: None,
        }
    }

    /// A ball of `radius` m centred at `center` in the body frame.
    pub fn ball(radius: f64, center: Vector3<f64>) -> Result<Self> {
        positive("radius", radius)?;
        // A ball on the body's z axis looks the same at every yaw.
        let symmetric = center.x == 0.0 && center.y == 0.0;
        Ok(Self::new(
            SharedShape::ball(radius),
            offset(center),
            symmetric,
        ))
    }

    /// A box with `half_extents` m centred at `center` in the body frame.
    pub fn cuboid(half_extents: Vector3<f64>, center: Vector3<f64>) -> Result<Self> {
        for k in 0..3 {
            positive(&format!("half_extents[{k}]"), half_extents[k])?;
        }
        Ok(Self::new(
            SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z),
            offset(center),
            false,
        ))
    }

    /// A vertical cylinder (axis = body z) of `radius` and `half_height` m, centred on the body origin.
    pub fn cylinder(radius: f64, half_height: f64) -> Result<Self> {
        positive("radius", radius)?;
        positive("half_height", half_height)?;
        Ok(Self::new(
            SharedShape::cylinder(half_height, radius),
            Isometry3::from_parts(Translation3::identity(), y_to_z()),
            true,
        ))
    }

    /// A vertical capsule: the segment from `-half_height` to `+half_height` on the body z axis,
    /// swept by a ball of `radius` m.
    pub fn capsule(radius: f64, half_height: f64) -> Result<Self> {
        positive("radius", radius)?;
        positive("half_height", half_height)?;
        Ok(Self::new(
            SharedShape::capsule_z(half_height, radius),
            Isometry3::identity(),
            true,
        ))
    }

    /// A downward cone FOV: apex at the sensor origin (the body origin), axis along −z, half-angle
    /// `half_angle` rad in (0, π/2), truncated by the plane at depth `range` m below the apex (so
    /// the base disc has radius `range · tan(half_angle)`).
    pub fn downward_cone(half_angle: f64, range: f64) -> Result<Self> {
        if !(half_angle > 0.0 && half_angle < std::f64::consts::FRAC_PI_2) {
            return Err(Error::param(
                "half_angle",
                format!("must be in (0, pi/2) rad, got {half_angle}"),
            ));
        }
        positive("range", range)?;
        let half_height = 0.5 * range;
        // parry's cone has its apex at +y·half_height; turned y→z it is at +z·half_height, so
        // shifting down by half_height puts the apex at the origin and the base at −range.
        let local = Isometry3::from_parts(Translation3::new(0.0, 0.0, -half_height), y_to_z());
        let mut cone = Self::new(
            SharedShape::cone(half_height, range * half_angle.tan()),
            local,
            true,
        );
        cone.downward_cone = Some(DownwardCone {
            tan_half_angle: half_angle.tan(),
            range,
        });
        Ok(cone)
    }

    /// A pyramidal frustum FOV looking down −z from the sensor origin: half-angles `half_angle_x`
    /// and `half_angle_y` rad (about the body y and x axes), between depths `near` and `range` m.
    pub fn downward_frustum(
        half_angle_x: f64,
        half_angle_y: f64,
        near: f64,
        range: f64,
    ) -> Result<Self> {
        for (field, angle) in [
            ("half_angle_x", half_angle_x),
            ("half_angle_y", half_angle_y),
        ] {
            if !(angle > 0.0 && angle < std::f64::consts::FRAC_PI_2) {
                return Err(Error::param(
                    field,
                    format!("must be in (0, pi/2) rad, got {angle}"),
                ));
            }
        }
        if !(near.is_finite() && near >= 0.0) {
            return Err(Error::param("near", format!("must be >= 0, got {near}")));
        }
        if !(range.is_finite() && range > near) {
            return Err(Error::param(
                "range",
                format!("must be finite and > near ({near}), got {range}"),
            ));
        }
        let (tx, ty) = (half_angle_x.tan(), half_angle_y.tan());
        // With near = 0 the frustum is a pyramid whose apex is the sensor origin.
        let mut corners = Vec::with_capacity(8);
        let depths: &[f64] = if near == 0.0 {
            corners.push(Point3::origin());
            &[range]
        } else {
            &[near, range]
        };
        for &depth in depths {
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                corners.push(Point3::new(sx * depth * tx, sy * depth * ty, -depth));
            }
        }
        let hull = ConvexPolyhedron::from_convex_hull(&corners)
            .ok_or_else(|| Error::param("range", "the frustum is degenerate"))?;
        Ok(Self::new(
            SharedShape::new(hull),
            Isometry3::identity(),
            false,
        ))
    }

    /// The parry shape, in its own frame.
    pub fn shape(&self) -> &dyn Shape {
        self.shape.as_ref()
    }

    /// The shape's offset in the carrying body's frame.
    pub fn local(&self) -> &Isometry3<f64> {
        &self.local
    }

    /// The radius, m, if the shape is a ball (centred at [`local`](Self::local)'s translation).
    pub fn ball_radius(&self) -> Option<f64> {
        self.ball_radius
    }

    /// The world centre of a ball shape carried by a body at `body` (for other shapes: where
    /// the shape's local origin is). Cheaper than [`placed`](Self::placed) for a ball at the
    /// body origin, the usual target and UAV body.
    pub fn center_at(&self, body: &Isometry3<f64>) -> Point3<f64> {
        let offset = self.local.translation.vector;
        if offset == Vector3::zeros() {
            Point3::from(body.translation.vector)
        } else {
            body * Point3::from(offset)
        }
    }

    /// The dimensions if the shape is a [`downward_cone`](Self::downward_cone) (apex at the
    /// body origin).
    pub fn downward_cone_dimensions(&self) -> Option<&DownwardCone> {
        self.downward_cone.as_ref()
    }

    /// Whether rotating the body about its z axis leaves the placed shape unchanged (then every
    /// yaw derivative of a distance to it is exactly zero).
    pub fn yaw_symmetric(&self) -> bool {
        self.yaw_symmetric
    }

    /// The shape's pose in the world when its body is at `body`.
    pub fn placed(&self, body: &Isometry3<f64>) -> Isometry3<f64> {
        body * self.local
    }

    /// World-frame bounding box when the body is at `body`.
    pub fn aabb(&self, body: &Isometry3<f64>) -> Aabb {
        if let Some(local) = &self.symmetric_aabb {
            // Only a rotation about z keeps the box; anything else (a tilted body) is computed.
            // A planar pose is recognised from its quaternion alone (no rotation of z).
            if is_yaw_only(body)
                || (body.rotation * Vector3::z() - Vector3::z()).norm_squared() < 1e-24
            {
                let t = body.translation.vector;
                return Aabb::new(local.mins + t, local.maxs + t);
            }
        }
        self.shape.compute_aabb(&self.placed(body))
    }

    /// World-frame centre of the shape's bounding box when the body is at `body` (the point lines
    /// of sight aim at).
    pub fn center(&self, body: &Isometry3<f64>) -> Point3<f64> {
        self.aabb(body).center()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downward_cone_has_its_apex_at_the_origin_and_base_at_range() {
        let cone = Geometry::downward_cone(0.5, 10.0).unwrap();
        let aabb = cone.aabb(&Isometry3::identity());
        let base_radius = 10.0 * 0.5f64.tan();
        assert!(aabb.maxs.z.abs() < 1e-12);
        assert!((aabb.mins.z + 10.0).abs() < 1e-12);
        assert!((aabb.maxs.x - base_radius).abs() < 1e-9);
        let pose = cone.placed(&Isometry3::identity());
        // A point just below the apex on the axis is inside; one just above is not.
        assert!(cone
            .shape()
            .contains_point(&pose, &Point3::new(0.0, 0.0, -0.01)));
        assert!(!cone
            .shape()
            .contains_point(&pose, &Point3::new(0.0, 0.0, 0.01)));
    }

    #[test]
    fn vertical_cylinder_stands_on_z() {
        let cylinder = Geometry::cylinder(1.0, 3.0).unwrap();
        let aabb = cylinder.aabb(&Isometry3::identity());
        assert!((aabb.maxs.z - 3.0).abs() < 1e-12);
        assert!((aabb.maxs.x - 1.0).abs() < 1e-12);
    }

    #[test]
    fn frustum_spans_its_depths_and_angles() {
        let f = Geometry::downward_frustum(0.3, 0.6, 1.0, 5.0).unwrap();
        let aabb = f.aabb(&Isometry3::identity());
        assert!((aabb.maxs.z + 1.0).abs() < 1e-9);
        assert!((aabb.mins.z + 5.0).abs() < 1e-9);
        assert!((aabb.maxs.x - 5.0 * 0.3f64.tan()).abs() < 1e-9);
        assert!((aabb.maxs.y - 5.0 * 0.6f64.tan()).abs() < 1e-9);
        let apex = Geometry::downward_frustum(0.3, 0.3, 0.0, 5.0).unwrap();
        assert!(apex.aabb(&Isometry3::identity()).maxs.z.abs() < 1e-9);
    }

    #[test]
    fn symmetric_boxes_are_the_same_as_parrys_at_any_yaw() {
        let cone = Geometry::downward_cone(0.4, 7.0).unwrap();
        for yaw in [0.0, 0.7, 2.0, -3.0] {
            let body = Isometry3::from_parts(
                Translation3::new(1.0, -2.0, 9.0),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            );
            let fast = cone.aabb(&body);
            let parry = cone.shape().compute_aabb(&cone.placed(&body));
            assert!(
                (fast.mins - parry.mins).norm() < 1e-9 && (fast.maxs - parry.maxs).norm() < 1e-9
            );
        }
    }

    #[test]
    fn bad_dimensions_name_the_field() {
        let err = Geometry::downward_cone(2.0, 1.0).unwrap_err();
        assert!(err.to_string().starts_with("half_angle"));
        let err = Geometry::ball(-1.0, Vector3::zeros()).unwrap_err();
        assert!(err.to_string().starts_with("radius"));
    }
}
