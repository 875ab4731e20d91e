/// Sizes of an agent's observation (the scenario's `[observation]` table).
///
/// Slots have fixed positions in the flat vector, each with a mask entry, so that one policy
/// network fits every episode of a scenario.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObservationConfig {
    /// Target slots. 0 (default) means one per scenario target, slot `k` = `target_k`. With
    /// fewer slots than targets, the slots hold the nearest known targets, nearest first; with
    /// more, the extra slots are masked padding (useful to share one network across scenarios).
    pub target_slots: usize,
    /// Nearest known obstacles within the UAV's detection range, nearest first. Default 4.
    pub obstacle_slots: usize,
    /// Nearest other live UAVs, nearest first. Default 3.
    pub uav_slots: usize,
    /// Length the relative positions and distances of targets and teammates (and ρ) are divided
    /// by, m: 0 (default) means the workspace's diagonal; a fixed length (e.g. 150 m, above the
    /// diagonal of every suite workspace) gives every scenario the same metre. Values beyond ±1
    /// are clipped. 0 or in [1e-3, 1e7].
    pub relative_scale: f64,
    /// Adds `targets[k].line_of_sight` to every target slot, before its mask: 1 when the segment
    /// from the UAV to the target's centre crosses no obstacle (the moving ones where they are),
    /// the sensing condition besides the FOV (a target in the FOV is measurable exactly when it
    /// is 1). One segment query per filled target slot and agent-step. Default `false`.
    pub target_line_of_sight: bool,
}

/// Largest accepted `observation.relative_scale`, m.
pub const MAX_RELATIVE_SCALE: f64 = 1e7;

impl ObservationConfig {
    /// Checks `relative_scale` (the slot counts are bounded with the layout size); the error
    /// names `relative_scale`.
    pub fn validate(&self) -> crate::Result<()> {
        let s = self.relative_scale;
        if !(s == 0.0 || (s.is_finite() && (1e-3..=MAX_RELATIVE_SCALE).contains(&s))) {
            return Err(crate::Error::param(
                "relative_scale",
                format!("must be 0 (the workspace diagonal) or in [1e-3, 1e7] m, got {s}"),
            ));
        }
        Ok(())
    }

    /// The length relative positions are divided by in a workspace of diagonal `diagonal`, m.
    pub fn relative_length(&self, diagonal: f64) -> f64 {
        if self.relative_scale > 0.0 {
            self.relative_scale
        } else {
            diagonal
        }
    }
}

impl Default for ObservationConfig {
    fn default() -> Self {
        ObservationConfig {
            target_slots: 0,
            obstacle_slots: 4,
            uav_slots: 3,
            relative_scale: 0.0,
            target_line_of_sight: false,
        }
    }
}
