use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The parameters of the grid-planning reference baselines ([`InformativeGreedyTeam`] and
/// [`PrivilegedRoutingTeam`]). A plain struct with documented defaults, like rapier's
/// `IntegrationParameters`; from Python a dict of the fields to change, unknown fields refused.
///
/// [`InformativeGreedyTeam`]: crate::policies::InformativeGreedyTeam
/// [`PrivilegedRoutingTeam`]: crate::policies::PrivilegedRoutingTeam
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaselineParams {
    /// Edge of the cubic cells of the occupancy grid over the workspace, m. Default 1.5; valid
    /// (0, 20], and the grid may have at most [`BaselineParams::MAX_CELLS`] cells.
    pub cell_size: f64,
    /// Clearance the UAV's body keeps from every obstacle and workspace face anywhere inside a
    /// free cell, m. Default 0.75; valid [0, 10].
    pub clearance: f64,
    /// How far ahead along the path the UAV steers (line of sight permitting), m. Default 6.0;
    /// valid (0, 100].
    pub lookahead: f64,
    /// Distance (body to body) within which other UAVs and known moving obstacles push the UAV
    /// away, m. Default 4.0; valid [0, 50].
    pub avoid_distance: f64,
    /// How long a UAV may hover in a target's measuring cells without the target's value
    /// changing before it gives that target up for the episode, s. Default 5.0; valid (0, 1e6].
    pub hold_timeout: f64,
    /// Length added to every path length in the informative greedy's value per length
    /// `V / (L + length_offset)` (so a target under the UAV is not worth infinitely much), m.
    /// Default 1.0; valid (0, 1000].
    pub length_offset: f64,
    /// Orderings privileged routing tries per re-plan (random insertion orders, each improved by local
    /// search; the first is the value-ordered one). Default 16; valid 1..=1000.
    pub restarts: usize,
    /// Distance per UAV over which privileged routing's routes reward information (the area under the
    /// entropy-removed-vs-distance curve up to it, from each re-plan), m. Default 100.0 (the
    /// leaderboard's budget per UAV); valid (0, 1e5].
    pub horizon: f64,
}

impl Default for BaselineParams {
    fn default() -> Self {
        BaselineParams {
            cell_size: 1.5,
            clearance: 0.75,
            lookahead: 6.0,
            avoid_distance: 4.0,
            hold_timeout: 5.0,
            length_offset: 1.0,
            restarts: 16,
            horizon: 100.0,
        }
    }
}

impl BaselineParams {
    /// The largest occupancy grid the baselines build (cells).
    pub const MAX_CELLS: usize = 4_000_000;

    /// Every field within its documented range; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let ranged = |name: &str, value: f64, lo: f64, lo_open: bool, hi: f64| {
            let above = if lo_open { value > lo } else { value >= lo };
            if value.is_finite() && above && value <= hi {
                Ok(())
            } else {
                let bracket = if lo_open { "(" } else { "[" };
                Err(Error::param(
                    name,
                    format!("must be in {bracket}{lo}, {hi}], got {value}"),
                ))
            }
        };
        ranged("cell_size", self.cell_size, 0.0, true, 20.0)?;
        ranged("clearance", self.clearance, 0.0, false, 10.0)?;
        ranged("lookahead", self.lookahead, 0.0, true, 100.0)?;
        ranged("avoid_distance", self.avoid_distance, 0.0, false, 50.0)?;
        ranged("hold_timeout", self.hold_timeout, 0.0, true, 1e6)?;
        ranged("length_offset", self.length_offset, 0.0, true, 1000.0)?;
        ranged("horizon", self.horizon, 0.0, true, 1e5)?;
        if !(1..=1000).contains(&self.restarts) {
            return Err(Error::param(
                "restarts",
                format!("must be in 1..=1000, got {}", self.restarts),
            ));
        }
        Ok(())
    }
}
