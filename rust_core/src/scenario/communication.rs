//! The `[communication]` section: how the UAVs' knowledge moves between them. The paper's
//! setting (Sec. II: "wireless communication is used to share current knowledge about the targets
//! and the obstacles between the UAVs and a central station") is the default, `central`; `range`
//! and `local` give every UAV its own beliefs, shared over a radio (`range`) or not at all.
use serde::{Deserialize, Serialize};

use super::field_error::at;
use crate::geometry::Workspace;
use crate::Result;

/// Most decision steps a message may take to arrive (`communication.latency_steps`).
pub const MAX_LATENCY_STEPS: u32 = 1000;
/// Most vector-clock entries in flight at once: `(UAVs + station) × latency_steps × UAVs` (one
/// pending message per node and step, each a clock of one entry per UAV).
pub const MAX_IN_FLIGHT_CLOCK_ENTRIES: usize = 1 << 24;

/// Who knows what (docs/task.md): one team belief, or one belief per UAV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CommunicationMode {
    /// Every measurement and discovery reaches one team belief at once (the paper's central
    /// station). Every UAV reads it.
    #[default]
    Central,
    /// Each UAV has its own beliefs; two live UAVs within `radius` m are linked and exchange what
    /// they hold (optionally only with a clear line of sight, with drops and latency).
    Range,
    /// Each UAV knows only its own measurements and discoveries (no links).
    Local,
}

/// How knowledge crosses the link graph of a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RelayMode {
    /// Within a step, across the whole connected component of the link graph (every member ends
    /// the step holding what any member holds, and records taken during the step reach the
    /// component at once when `latency_steps = 0`).
    #[default]
    Component,
    /// One hop per step: each node receives what its direct neighbours held at the step's end.
    Hop,
}

/// Which belief a UAV's information reward (and its `information_gain`) is measured on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InformationReward {
    /// The entropy the UAV's own reading removed from its own belief.
    #[default]
    Own,
    /// The entropy the reading removed from the union of all knowledge (what a central station
    /// would hold; the same as `own` in `central` mode).
    Union,
}

/// A fixed ground station: a radio node (it holds and relays knowledge, it does not plan) that
/// plays the paper's central station within its range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundStationSpec {
    /// Antenna position, m; inside the workspace.
    pub position: [f64; 3],
    /// Link range to a UAV, m; > 0 (may be `inf`).
    pub radius: f64,
}

/// The `[communication]` section. Every field has a default; the defaults are the paper's
/// central station.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CommunicationSpec {
    /// `central` (default), `range` or `local`.
    pub mode: CommunicationMode,
    /// `range`: link range between two UAVs, m; > 0, may be `inf`. Default 30.
    pub radius: f64,
    /// `range`: whether a link also needs a clear line of sight (no obstacle, known or not, cuts
    /// the segment between the two antennas). Default false.
    pub line_of_sight: bool,
    /// `range`: probability that a link of the step's graph is lost for that step, drawn per link
    /// and step from the world's seeded generator (only when > 0); in [0, 1]. Default 0.
    pub drop_probability: f64,
    /// `range`: what is sent at the end of a decision step arrives this many steps later;
    /// 0..=1000. Default 0.
    pub latency_steps: u32,
    /// `range`: `component` (default) or `hop`.
    pub relay: RelayMode,
    /// `range`: an optional fixed ground station. Default none.
    pub ground_station: Option<GroundStationSpec>,
    /// `own` (default) or `union`: the belief the information reward is measured on.
    pub reward: InformationReward,
    /// A target whose union entropy is at or below this many bits counts as resolved; a reading
    /// of a resolved target is counted as redundant. Finite, >= 0. Default 0.1.
    pub resolved_entropy: f64,
}

impl Default for CommunicationSpec {
    fn default() -> Self {
        CommunicationSpec {
            mode: CommunicationMode::Central,
            radius: 30.0,
            line_of_sight: false,
            drop_probability: 0.0,
            latency_steps: 0,
            relay: RelayMode::Component,
            ground_station: None,
            reward: InformationReward::Own,
            resolved_entropy: 0.1,
        }
    }
}

impl CommunicationSpec {
    /// Whether each UAV holds its own knowledge (`range` or `local`).
    pub fn per_uav(&self) -> bool {
        self.mode != CommunicationMode::Central
    }

    /// Whether records taken during a step reach the taker's whole component at once.
    pub fn floods_within_step(&self) -> bool {
        self.mode == CommunicationMode::Range
            && self.relay == RelayMode::Component
            && self.latency_steps == 0
    }

    /// Copies of the targets' beliefs one world of `scenario` may hold: the union, plus one per
    /// UAV when each UAV has its own.
    pub fn belief_copies(&self, num_uavs: usize) -> usize {
        if self.per_uav() {
            num_uavs.saturating_add(1)
        } else {
            1
        }
    }

    /// Checks the section (errors name `communication.<field>`): a ground station inside
    /// `workspace` (the scenario's, validated), the clock entries in flight among `num_uavs`
    /// UAVs within their limit.
    pub(crate) fn validate(&self, workspace: &Workspace, num_uavs: usize) -> Result<()> {
        let spec = self;
        let path = |field: &str| format!("communication.{field}");
        if spec.radius.is_nan() || spec.radius <= 0.0 {
            return Err(at(
                path("radius"),
                format!("must be > 0 (inf allowed), got {}", spec.radius),
            ));
        }
        if !(0.0..=1.0).contains(&spec.drop_probability) {
            return Err(at(
                path("drop_probability"),
                format!("must be in [0, 1], got {}", spec.drop_probability),
            ));
        }
        if spec.latency_steps > MAX_LATENCY_STEPS {
            return Err(at(
                path("latency_steps"),
                format!(
                    "must be at most {MAX_LATENCY_STEPS}, got {}",
                    spec.latency_steps
                ),
            ));
        }
        if !(spec.resolved_entropy.is_finite() && spec.resolved_entropy >= 0.0) {
            return Err(at(
                path("resolved_entropy"),
                format!("must be finite and >= 0, got {}", spec.resolved_entropy),
            ));
        }
        if let Some(station) = &spec.ground_station {
            if let Some(k) = station.position.iter().position(|v| !v.is_finite()) {
                return Err(at(
                    format!("communication.ground_station.position[{k}]"),
                    "must be finite",
                ));
            }
            let inside = (0..3)
                .all(|k| (workspace.min[k]..=workspace.max[k]).contains(&station.position[k]));
            if !inside {
                return Err(at(
                    "communication.ground_station.position",
                    format!("must lie inside the workspace, got {:?}", station.position),
                ));
            }
            if station.radius.is_nan() || station.radius <= 0.0 {
                return Err(at(
                    "communication.ground_station.radius",
                    format!("must be > 0 (inf allowed), got {}", station.radius),
                ));
            }
        }
        if spec.mode != CommunicationMode::Range {
            // The radio's settings mean nothing without a radio: a set one is a mistake to report.
            let defaults = CommunicationSpec::default();
            let radio_fields = [
                ("radius", spec.radius != defaults.radius),
                (
                    "line_of_sight",
                    spec.line_of_sight != defaults.line_of_sight,
                ),
                (
                    "drop_probability",
                    spec.drop_probability != defaults.drop_probability,
                ),
                (
                    "latency_steps",
                    spec.latency_steps != defaults.latency_steps,
                ),
                ("relay", spec.relay != defaults.relay),
                ("ground_station", spec.ground_station.is_some()),
            ];
            if let Some((field, _)) = radio_fields.iter().find(|(_, set)| *set) {
                return Err(at(
                    path(field),
                    format!(
                        "applies to mode = \"range\" only (mode is \"{}\")",
                        mode_name(spec.mode)
                    ),
                ));
            }
        }
        let r = num_uavs;
        let nodes = r + usize::from(spec.ground_station.is_some());
        let in_flight = nodes
            .saturating_mul(spec.latency_steps as usize)
            .saturating_mul(r);
        if in_flight > MAX_IN_FLIGHT_CLOCK_ENTRIES {
            return Err(at(
                path("latency_steps"),
                format!(
                    "{} steps of latency among {nodes} nodes keep {in_flight} clock entries in \
                     flight, at most {MAX_IN_FLIGHT_CLOCK_ENTRIES}",
                    spec.latency_steps
                ),
            ));
        }
        Ok(())
    }
}

fn mode_name(mode: CommunicationMode) -> &'static str {
    match mode {
        CommunicationMode::Central => "central",
        CommunicationMode::Range => "range",
        CommunicationMode::Local => "local",
    }
}
