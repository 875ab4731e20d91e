//! The scenario's per-UAV budgets (`[budget]`): a UAV that has spent its distance budget leaves
//! play like a UAV that has landed (not collided).
use super::events::StepOutcome;
use super::state::World;
use crate::Result;

impl World {
    /// Sub-step phase (2b), after the physics: every flying UAV whose distance flown has reached
    /// `budget.distance` leaves play (no collision is recorded; its dwell timers stop).
    pub(super) fn spend_budgets(&mut self, outcome: &mut StepOutcome) {
        let budget = &self.scenario.budget;
        for (j, uav) in self.uavs.iter_mut().enumerate() {
            if uav.alive && budget.distance_spent(uav.distance_flown) {
                uav.alive = false;
                uav.dwell.clear();
                outcome.budget_spent[j] = true;
            }
        }
    }

    /// Whether UAV `uav` has left play by spending its budget (a collided UAV has not).
    pub fn budget_spent(&self, uav: usize) -> Result<bool> {
        self.check_uav(uav)?;
        let u = &self.uavs[uav];
        Ok(!u.alive && u.collision.is_none())
    }
}
