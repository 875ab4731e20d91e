//! The `[budget]` section: per-UAV resource budgets that end a UAV's part of the episode.
use serde::{Deserialize, Serialize};

use super::field_error::at;
use crate::Result;

/// Largest accepted `budget.distance`, m (far beyond any workspace the engine is meant for).
pub const MAX_DISTANCE_BUDGET: f64 = 1e7;

/// Per-UAV budgets. A UAV whose budget is spent leaves play like a UAV that has landed: it stops
/// flying, sensing and colliding, is not counted as collided (no collision penalty), and the
/// episode ends when no UAV is left in play.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BudgetSpec {
    /// Path length each UAV may fly, m, in [0, 1e7]; 0 means no budget. The UAV leaves play at
    /// the end of the physics sub-step in which its distance flown reaches the budget (so it
    /// overshoots by less than one sub-step's travel). Default 0.
    pub distance: f64,
}

impl Default for BudgetSpec {
    fn default() -> Self {
        BudgetSpec { distance: 0.0 }
    }
}

impl BudgetSpec {
    /// Checks every field; the error names it (`budget.distance`).
    pub fn validate(&self) -> Result<()> {
        let d = self.distance;
        if !(d.is_finite() && (0.0..=MAX_DISTANCE_BUDGET).contains(&d)) {
            return Err(at(
                "budget.distance",
                format!("must be finite and in [0, {MAX_DISTANCE_BUDGET:e}] m, got {d}"),
            ));
        }
        Ok(())
    }

    /// Whether a UAV that has flown `distance_flown` m has spent its distance budget.
    pub fn distance_spent(&self, distance_flown: f64) -> bool {
        self.distance > 0.0 && distance_flown >= self.distance
    }
}
