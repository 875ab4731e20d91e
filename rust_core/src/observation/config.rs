/// Sizes of an agent's observation (the scenario's `[observation]` table).
///
/// Slots have fixed positions in the flat vector, each with a mask entry, so that one policy
/// network fits every episode of a scenario.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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
}

impl Default for ObservationConfig {
    fn default() -> Self {
        ObservationConfig {
            target_slots: 0,
            obstacle_slots: 4,
            uav_slots: 3,
        }
    }
}
