//! The engine objects a shape, FOV or sensor spec describes (parry geometries, likelihood
//! models); errors name the spec's own fields, which the caller roots under its path.
use parry3d_f64::na::Vector3;

use super::schema::{FovSpec, OutsideRangeSpec, SensorSpec, ShapeSpec};
use crate::geometry::Geometry;
use crate::info::{OutsideRange, SensorModel};
use crate::{Error, Result};

impl ShapeSpec {
    /// The parry geometry of this shape (errors name the shape's fields).
    pub fn geometry(&self) -> Result<Geometry> {
        match *self {
            ShapeSpec::Ball { radius } => Geometry::ball(radius, Vector3::zeros()),
            ShapeSpec::Cuboid { half_extents } => {
                Geometry::cuboid(Vector3::from(half_extents), Vector3::zeros())
            }
            ShapeSpec::Cylinder {
                radius,
                half_height,
            } => Geometry::cylinder(radius, half_height),
            ShapeSpec::Capsule {
                radius,
                half_height,
            } => Geometry::capsule(radius, half_height),
            ShapeSpec::Wall {
                length,
                thickness,
                height,
            } => {
                for (field, value) in [
                    ("length", length),
                    ("thickness", thickness),
                    ("height", height),
                ] {
                    if !(value.is_finite() && value > 0.0) {
                        return Err(Error::param(
                            field,
                            format!("must be finite and > 0, got {value}"),
                        ));
                    }
                }
                Geometry::cuboid(
                    Vector3::new(0.5 * length, 0.5 * thickness, 0.5 * height),
                    Vector3::zeros(),
                )
            }
        }
    }
}

impl FovSpec {
    /// The parry geometry of this FOV in the body frame.
    pub fn geometry(&self) -> Result<Geometry> {
        match *self {
            FovSpec::Cone { half_angle, range } => Geometry::downward_cone(half_angle, range),
            FovSpec::Ball { radius, center } => Geometry::ball(radius, Vector3::from(center)),
            FovSpec::Box {
                half_extents,
                center,
            } => Geometry::cuboid(Vector3::from(half_extents), Vector3::from(center)),
            FovSpec::Frustum {
                half_angle_x,
                half_angle_y,
                near,
                range,
            } => Geometry::downward_frustum(half_angle_x, half_angle_y, near, range),
        }
    }
}

impl SensorSpec {
    /// The likelihood model of this sensor over `num_classes` classes.
    pub fn model(&self, num_classes: usize) -> Result<SensorModel> {
        match self {
            SensorSpec::Gaussian { sigma } => SensorModel::gaussian(*sigma, num_classes),
            SensorSpec::RangeLimited {
                lo,
                hi,
                sigma,
                outside,
            } => {
                let mode = match outside {
                    OutsideRangeSpec::Confined => OutsideRange::Confined,
                    OutsideRangeSpec::Uniform => OutsideRange::Uniform,
                    OutsideRangeSpec::Symbol => OutsideRange::Symbol,
                };
                SensorModel::range_limited(*lo, *hi, *sigma, num_classes, mode)
            }
            SensorSpec::Table { matrix } => {
                if matrix.len() != num_classes {
                    return Err(Error::param(
                        "matrix",
                        format!("has {} rows, num_classes is {num_classes}", matrix.len()),
                    ));
                }
                SensorModel::table(matrix)
            }
        }
    }
}
