//! The targets and their shared beliefs.
use parry3d_f64::na::Isometry3;

use super::state::World;
use crate::geometry::Geometry;
use crate::info::Belief;
use crate::Result;

impl World {
    /// The team's belief of target `target` (the union of all knowledge; in `central` mode the
    /// one every UAV reads).
    pub fn belief(&self, target: usize) -> Result<&Belief> {
        self.check_target(target)?;
        Ok(self.beliefs.belief(target))
    }

    /// Entropy of target `target`'s belief, bits.
    pub fn entropy(&self, target: usize) -> Result<f64> {
        self.check_target(target)?;
        Ok(self.beliefs.entropy(target))
    }

    /// UAV `uav`'s information value for target `target`, bits (eq. (7), cached): V under its
    /// sensor on its own belief, 0 when it has already measured the target (unless re-measurement
    /// is allowed) and 0 for targets it does not know of (the planner must not see them). This
    /// is the V_i the planner's eq. (11) uses. In `central` mode its belief is the team's.
    pub fn information_value(&self, uav: usize, target: usize) -> Result<f64> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.own_value(uav, target))
    }

    /// Whether target `target` is known to the team (a priori or discovered by any UAV).
    pub fn target_known(&self, target: usize) -> Result<bool> {
        self.check_target(target)?;
        Ok(self.target_known[target])
    }

    /// Whether UAV `uav` has measured target `target` in this episode.
    pub fn measured_by(&self, uav: usize, target: usize) -> Result<bool> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.measured_by[uav * self.num_targets() + target])
    }

    /// The true class of target `target` in this episode (hidden from policies; for evaluation).
    pub fn true_class(&self, target: usize) -> Result<i64> {
        self.check_target(target)?;
        Ok(self.true_classes[target])
    }

    /// World pose of target `target`.
    pub fn target_pose(&self, target: usize) -> Result<Isometry3<f64>> {
        self.check_target(target)?;
        Ok(self.fixed.target_poses[target])
    }

    /// Geometry of target `target`.
    pub fn target_shape(&self, target: usize) -> Result<&Geometry> {
        self.check_target(target)?;
        Ok(&self.fixed.compiled.target_shapes[target])
    }

    /// [`information_value`](Self::information_value) without the index checks.
    pub(super) fn own_value(&self, uav: usize, target: usize) -> f64 {
        self.value_seen_by(uav, uav, target)
    }
}
