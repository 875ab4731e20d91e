//! Validation of the placed objects: obstacles (pose, shape, motion) and targets (pose, shape,
//! prior, true class), each inside the workspace.
use parry3d_f64::na::Isometry3;

use super::field_checks::{finite_positive, finite_vector};
use super::field_error::{at, under};
use super::schema::{MotionSpec, ObstacleSpec, ShapeSpec, TargetSpec};
use crate::geometry::{pose_at, Geometry, Workspace};
use crate::Result;

/// Checks the pose of the target or obstacle at `path` and builds its shape, which must lie
/// inside the workspace there.
fn placed_object(
    path: &str,
    position: [f64; 3],
    yaw: f64,
    shape: &ShapeSpec,
    workspace: &Workspace,
) -> Result<(Geometry, Isometry3<f64>)> {
    finite_vector(&format!("{path}.position"), &position)?;
    if !yaw.is_finite() {
        return Err(at(format!("{path}.yaw"), "must be finite"));
    }
    let geometry = shape
        .geometry()
        .map_err(|e| under(&format!("{path}.shape"), e))?;
    let pose = pose_at(position, yaw);
    if !workspace.contains_aabb(&geometry.aabb(&pose)) {
        return Err(at(
            format!("{path}.position"),
            "must keep the whole shape inside the workspace",
        ));
    }
    Ok((geometry, pose))
}

impl ObstacleSpec {
    /// Checks the obstacle at `path` (its pose, shape and motion, all inside `workspace`) and
    /// builds its shape at its start pose.
    pub(crate) fn validate(
        &self,
        path: &str,
        workspace: &Workspace,
    ) -> Result<(Geometry, Isometry3<f64>)> {
        let (shape, pose) = placed_object(path, self.position, self.yaw, &self.shape, workspace)?;
        match &self.motion {
            MotionSpec::Static => {}
            MotionSpec::Bounce { velocity } => {
                finite_vector(&format!("{path}.motion.velocity"), velocity)?
            }
            MotionSpec::Waypoints { points, speed } => {
                finite_positive(&format!("{path}.motion.speed"), *speed)?;
                if points.is_empty() {
                    return Err(at(
                        format!("{path}.motion.points"),
                        "needs at least one point",
                    ));
                }
                for (w, point) in points.iter().enumerate() {
                    let point_path = format!("{path}.motion.points[{w}]");
                    finite_vector(&point_path, point)?;
                    if !workspace.contains_aabb(&shape.aabb(&pose_at(*point, self.yaw))) {
                        return Err(at(
                            point_path,
                            "the obstacle must stay inside the workspace there",
                        ));
                    }
                }
            }
        }
        Ok((shape, pose))
    }
}

impl TargetSpec {
    /// Checks the target at `path` (its pose and shape inside `workspace`, clear of the
    /// obstacles: `first_overlap` gives the first obstacle a placed shape overlaps; its prior and
    /// true class over `num_classes` classes) and builds its shape.
    pub(crate) fn validate(
        &self,
        path: &str,
        num_classes: usize,
        workspace: &Workspace,
        first_overlap: impl Fn(&Geometry, &Isometry3<f64>) -> Option<usize>,
    ) -> Result<Geometry> {
        let k = num_classes;
        let (shape, pose) = placed_object(path, self.position, self.yaw, &self.shape, workspace)?;
        if let Some(j) = first_overlap(&shape, &pose) {
            return Err(at(
                format!("{path}.position"),
                format!("overlaps obstacles[{j}]"),
            ));
        }
        if let Some(prior) = &self.prior {
            if prior.len() != k {
                return Err(at(
                    format!("{path}.prior"),
                    format!("has {} entries, num_classes is {k}", prior.len()),
                ));
            }
            crate::info::Belief::from_prior(prior).map_err(|e| under(path, e))?;
        }
        if let Some(class) = self.true_class {
            if class < 1 || class > k as i64 {
                return Err(at(
                    format!("{path}.true_class"),
                    format!("must be in 1..={k}, got {class}"),
                ));
            }
            if let Some(prior) = &self.prior {
                if prior[(class - 1) as usize] <= 0.0 {
                    return Err(at(
                        format!("{path}.true_class"),
                        format!("class {class} has prior probability 0"),
                    ));
                }
            }
        }
        Ok(shape)
    }
}
