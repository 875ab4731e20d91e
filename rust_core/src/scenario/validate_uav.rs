//! Validation of one UAV's spec: its pose, command and action heads, sizes, airframe and limits,
//! and its body inside the workspace (its sensor and FOV are built by the spec objects).
use parry3d_f64::na::Vector3;

use super::field_checks::{finite_non_negative, finite_positive, finite_vector};
use super::field_error::{at, under};
use super::schema::UavSpec;
use crate::flight::{ActionHead, CommandKind, DynamicsMode};
use crate::geometry::{pose_at, Geometry, Workspace};
use crate::Result;

impl UavSpec {
    /// Checks the UAV at `path` (`uavs[i]`) but its sensor, FOV and body placement: pose, the
    /// command a dynamics mode can take, the action head, sizes, airframe (with `physics_dt`),
    /// limits and the actuators they need.
    pub(crate) fn validate(&self, path: &str, physics_dt: f64) -> Result<()> {
        finite_vector(&format!("{path}.position"), &self.position)?;
        if !self.yaw.is_finite() {
            return Err(at(format!("{path}.yaw"), "must be finite"));
        }
        if self.command == CommandKind::ThrustTorque && self.dynamics == DynamicsMode::Kinematic {
            return Err(at(
                format!("{path}.command"),
                "thrust_torque needs dynamics = \"full\" (the kinematic model has no thrust)",
            ));
        }
        if self.action == ActionHead::TrackedVelocity && self.command == CommandKind::ThrustTorque {
            return Err(at(
                format!("{path}.action"),
                "tracked_velocity drives accel, velocity or waypoint commands, not thrust_torque",
            ));
        }
        finite_positive(&format!("{path}.body_radius"), self.body_radius)?;
        finite_non_negative(&format!("{path}.detection_range"), self.detection_range)?;
        self.airframe
            .validate()
            .map_err(|e| under(&format!("{path}.airframe"), e))?;
        crate::flight::check_physics_dt(&self.airframe, self.dynamics, physics_dt)
            .map_err(|e| at("physics_dt", format!("{} (for {path}.airframe)", e)))?;
        // The flight module's limit errors already name `limits.<field>`.
        self.limits.validate().map_err(|e| under(path, e))?;
        crate::flight::check_actuator_limits(&self.airframe, &self.limits)
            .map_err(|e| under(path, e))
    }

    /// The UAV's body (a ball of `body_radius`), which must lie inside `workspace` above the
    /// ground at its start pose; errors name `path` (`uavs[i]`).
    pub(crate) fn body(&self, path: &str, workspace: &Workspace) -> Result<Geometry> {
        let body =
            Geometry::ball(self.body_radius, Vector3::zeros()).map_err(|e| under(path, e))?;
        let aabb = body.aabb(&pose_at(self.position, self.yaw));
        if !workspace.contains_aabb(&aabb) || aabb.mins.z <= workspace.ground() {
            return Err(at(
                format!("{path}.position"),
                "the UAV body must lie inside the workspace, above the ground",
            ));
        }
        Ok(body)
    }
}

/// Checks that no two UAVs' bodies overlap at their start positions (the error names the later).
pub(crate) fn check_uav_overlaps(uavs: &[UavSpec]) -> Result<()> {
    for i in 0..uavs.len() {
        for j in 0..i {
            let (a, b) = (&uavs[i], &uavs[j]);
            let gap = (Vector3::from(a.position) - Vector3::from(b.position)).norm();
            if gap <= a.body_radius + b.body_radius {
                return Err(at(
                    format!("uavs[{i}].position"),
                    format!("overlaps uavs[{j}]"),
                ));
            }
        }
    }
    Ok(())
}
