//! Validation of the scenario-wide settings: classes and time steps, the workspace, rewards.
use super::field_checks::{finite_non_negative, finite_positive, finite_vector};
use super::field_error::at;
use super::schema::{RewardSpec, Scenario, WorkspaceSpec};
use crate::geometry::Workspace;
use crate::info::MAX_CLASSES;
use crate::Result;

/// The time steps a scenario's settings give, in physics sub-steps.
pub(crate) struct SubSteps {
    /// Per decision.
    pub per_decision: u32,
    /// A target must stay measurable (dwell time, rounded up; at least 1).
    pub dwell: u32,
}

impl Scenario {
    /// Checks `num_classes`, the decision period and physics step (a whole number of sub-steps
    /// per decision, within the limit), the dwell time and entropy threshold.
    pub(crate) fn validate_steps(&self) -> Result<SubSteps> {
        let k = self.num_classes;
        if !(2..=MAX_CLASSES).contains(&k) {
            return Err(at(
                "num_classes",
                format!("must be in 2..={MAX_CLASSES}, got {k}"),
            ));
        }
        finite_positive("decision_period", self.decision_period)?;
        finite_positive("physics_dt", self.physics_dt)?;
        let ratio = self.decision_period / self.physics_dt;
        let substeps = ratio.round();
        if substeps < 1.0 || (ratio - substeps).abs() > 1e-6 * ratio.max(1.0) {
            return Err(at(
                "physics_dt",
                format!("decision_period / physics_dt must be a whole number >= 1, got {ratio}"),
            ));
        }
        if substeps > super::limits::MAX_SUBSTEPS_PER_DECISION {
            return Err(at("physics_dt", "more than 1e6 sub-steps per decision"));
        }
        finite_non_negative("dwell_time", self.dwell_time)?;
        finite_non_negative("entropy_threshold", self.entropy_threshold)?;
        // Whole sub-steps, rounded up (a hair of tolerance so 0.5 / 0.005 stays 100).
        let dwell = ((self.dwell_time / self.physics_dt) - 1e-9).ceil().max(1.0);
        Ok(SubSteps {
            per_decision: substeps as u32,
            dwell: dwell as u32,
        })
    }
}

impl WorkspaceSpec {
    /// Checks the box at `path` (finite corners, `min < max` on every axis) and builds it.
    pub(crate) fn validate(&self, path: &str) -> Result<Workspace> {
        finite_vector(&format!("{path}.min"), &self.min)?;
        finite_vector(&format!("{path}.max"), &self.max)?;
        for axis in 0..3 {
            if self.min[axis] >= self.max[axis] {
                return Err(at(
                    format!("{path}.max[{axis}]"),
                    format!(
                        "must be > {path}.min[{axis}] ({}), got {}",
                        self.min[axis], self.max[axis]
                    ),
                ));
            }
        }
        Ok(Workspace::new(self.min, self.max))
    }
}

impl RewardSpec {
    /// Checks the team share (in [0, 1]) and the penalties (finite, >= 0) at `path`.
    pub(crate) fn validate(&self, path: &str) -> Result<()> {
        if !(0.0..=1.0).contains(&self.team_share) {
            return Err(at(
                format!("{path}.team_share"),
                format!("must be in [0, 1], got {}", self.team_share),
            ));
        }
        finite_non_negative(&format!("{path}.distance_penalty"), self.distance_penalty)?;
        finite_non_negative(&format!("{path}.energy_penalty"), self.energy_penalty)?;
        finite_non_negative(&format!("{path}.collision_penalty"), self.collision_penalty)
    }
}
