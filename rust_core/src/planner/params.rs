use super::value_zeroing::ValueZeroing;
use crate::{Error, Result};

/// Gains and thresholds of the APF planner (paper Sec. III–IV), the scenario's `[planner]` table.
///
/// The potential is *specific*, per kilogram of the UAV's mass: eq. (12) divides the force
/// `∇U` by M, so measuring U in J/kg lets one set of gains serve every airframe (each gain here
/// is the paper's gain divided by M; the yaw term is scaled back by M/I). Defaults make each
/// target a local well about 7 m wide (so wells do not merge into one bowl between targets and
/// a far group of targets cannot outpull a near one; a UAV on the plateau between wells stalls
/// and escapes by the roadmap, Sec. IV) and make obstacles push hard within 1 m.
///
/// Like rapier's `IntegrationParameters`: a plain struct with documented defaults; scenario files
/// may set any subset of the fields, and unknown fields are rejected. Every float field is at
/// most `MAX_PLANNER_VALUE` (1e6) and `escape_milestones` at most `MAX_ESCAPE_MILESTONES`.
///
/// Two named settings: the defaults are `apf_plus`, the planner with the project's extensions
/// ([`PlannerParams::plus`]); [`PlannerParams::paper`] is `apf_paper`, eqs. (8)–(12) and Sec. IV
/// as written plus Sec. V-A's zeroing rule. The extensions, each one field: `escape_min_value`
/// and `attraction_min_value` (value thresholds, 0 in the paper), `value_zeroing` (per UAV
/// instead of per sensor model). Both settings share the flight-safety additions the paper does
/// not specify (velocity `damping`, the `trap_*` oscillation detector, the escape clearance and
/// the repulsion kept along escape paths).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// η1 of eq. (10): obstacle repulsion gain (m³/s², so that ∇U is an acceleration).
    /// Default 40.0 (3.3 m/s² at 2 m from an obstacle with d0 = 6 m: the UAV starts braking
    /// early enough to stop from the 2 m/s default speed limit through the controller's lag).
    pub eta1: f64,
    /// d0 of eq. (10): obstacle (and workspace face) influence distance (m). Default 6.0.
    pub d0: f64,
    /// Repulsion gain between UAVs (eq. (10) form, own gain; m³/s²). Default 200.0: two UAVs
    /// close at up to twice the speed limit, so their repulsion must reach ~3 m/s² at 3.5 m.
    pub eta_uav: f64,
    /// Influence distance between UAVs (m). Default 10.0.
    pub d0_uav: f64,
    /// η2 of eq. (11): target attraction gain (1/s²: the pull is `η2 ρ e^{−ρ²/(2s)}` m/s²).
    /// Default 0.5.
    pub eta2: f64,
    /// σ of eq. (11): influence parameter (m²/bit, with `a`). Default 15.0 (eq. (11)'s pull
    /// grows with ρ up to √s, so wider wells let several far targets outpull a near one).
    pub sigma: f64,
    /// a of eq. (11): influence scale (dimensionless). Default 1.0. The pull peaks at
    /// `ρ = √(σ V a)`: about 7.4 m for V = 3.67 bits with the defaults.
    pub a: f64,
    /// Velocity damping added to eq. (12)'s acceleration (1/s); 0 is the paper's form.
    /// Default 1.0 (with η2 = 0.5 the approach to a target is about critically damped).
    pub damping: f64,
    /// ‖∇U‖ (m/s²) below which, with no measurement coming, the UAV may be in a local minimum
    /// (or on a plateau between wells). Default 0.3.
    pub gradient_threshold: f64,
    /// Speed (m/s) below which the UAV counts as stalled (with a small gradient). Default 0.3.
    pub stall_speed: f64,
    /// How long (s) the stall must last before minimum-escaping mode starts. Default 2.0.
    pub stall_time: f64,
    /// A UAV that stays within this distance (m) of one point for `trap_time`, with no
    /// measurement coming, is trapped too (oscillating around a minimum). Default 5.0.
    pub trap_radius: f64,
    /// See `trap_radius` (s). Default 10.0.
    pub trap_time: f64,
    /// Whether minimum-escaping mode is enabled (off: pure gradient navigation). Default true.
    pub escape_enabled: bool,
    /// Smallest information value (bits) a target must have for this UAV for minimum-escaping
    /// mode to head for it. A stall with no such target is "nothing worth going for", not a
    /// trap: the UAV holds (the paper's precise UAV "will tend to move very slowly" until a wide
    /// reading makes a target worth measuring), and an escape under way is abandoned when its
    /// target's value drops below this (the paper's second UAV "will not likely try" to reach a
    /// target already measured by a UAV with the same sensor). An `apf_plus` extension: 0 (the
    /// paper, `apf_paper`) escapes for any target with V > 0. Unit bits; default 1.0 (between a wide σ = 5 reading's 3.67
    /// bits on a uniform target and the 0.36 bits of the precise sensor on it, or the 0.5 bits
    /// of a second σ = 5 reading). Valid range `[0, ∞)`.
    pub escape_min_value: f64,
    /// Information value (bits) below which a target is left to a teammate: a target worth
    /// less than this to the UAV, and more to some live teammate, adds no eq. (11) term to its
    /// eq. (8) and does not hold it in measuring mode (`planner::attracts`). An `apf_plus`
    /// extension (an implicit target assignment: it reads teammates' values, where the paper's
    /// UAVs do not coordinate target assignment). With every V > 0 pulling (0 here, eq. (8) as
    /// written, `apf_paper`), the precise UAV of `paper_heterogeneous`
    /// drifts into the C-target regions of 0.36-bit targets (the range-limited sensor on a
    /// uniform target, worth 3.67 bits to the wide UAV) — 14 of its 43 measurements over 20
    /// seeds; the paper's precise UAV "will tend to move very slowly" until a wide reading makes
    /// a target worth measuring. Low values nobody gains more from (a second reading by equal
    /// sensors) still attract. Unit bits; default 1.0 (as `escape_min_value`). Valid range `[0, ∞)`.
    pub attraction_min_value: f64,
    /// Whose measurement zeroes a target's information value for this UAV's planner (Sec. V-A):
    /// `"per_uav"` (the UAV's own, default: the `apf_plus` extension) or `"per_sensor"` (any
    /// UAV carrying the same sensor model, the paper's rule). Only the planner reads it: the
    /// world still lets a teammate with the same sensor take a measurement it flies through.
    pub value_zeroing: ValueZeroing,
    /// Milestones sampled for an escape roadmap. Default 300.
    pub escape_milestones: usize,
    /// Margin (m) added around the box spanned by the UAV and the C-target region to form the
    /// random subspace Q. Default 3.0.
    pub escape_margin: f64,
    /// Longest roadmap edge (m), raised to 1.5 × the milestones' mean spacing in large
    /// subspaces. Default 6.0.
    pub escape_connection_radius: f64,
    /// Clearance (m) a milestone or edge keeps from obstacles (and the workspace faces).
    /// Default 1.0 (measured: with 0.5, escape paths hugging an obstacle hit it through the
    /// controller's lag: 1 of 50 procedural 4-UAV worlds and 2 of 10 `paper_wall` seeds; with 1.0
    /// none of the 50). Valid range `[0, ∞)`.
    pub escape_clearance: f64,
    /// Distance (m) at which a roadmap waypoint counts as reached. Default 0.5.
    pub waypoint_tolerance: f64,
    /// Longest time (s) spent following one escape path before gradient navigation resumes.
    /// Default 30.0.
    pub escape_timeout: f64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            eta1: 40.0,
            d0: 6.0,
            eta_uav: 200.0,
            d0_uav: 10.0,
            eta2: 0.5,
            sigma: 15.0,
            a: 1.0,
            damping: 1.0,
            gradient_threshold: 0.3,
            stall_speed: 0.3,
            stall_time: 2.0,
            trap_radius: 5.0,
            trap_time: 10.0,
            escape_enabled: true,
            escape_min_value: 1.0,
            attraction_min_value: 1.0,
            value_zeroing: ValueZeroing::PerUav,
            escape_milestones: 300,
            escape_margin: 3.0,
            escape_connection_radius: 6.0,
            escape_clearance: 1.0,
            waypoint_tolerance: 0.5,
            escape_timeout: 30.0,
        }
    }
}

/// Most milestones of one escape roadmap (`escape_milestones`): connecting them is quadratic in
/// their number, about 0.5 s per roadmap at this bound.
pub const MAX_ESCAPE_MILESTONES: usize = 4096;
/// Largest value of every float field (gains, distances in m, times in s): far above any useful
/// value, low enough that the potentials, their gradients and the escape subspace stay finite.
pub const MAX_PLANNER_VALUE: f64 = 1e6;

impl PlannerParams {
    /// `apf_plus`: the defaults, with the project's extensions (see the struct's doc).
    pub fn plus() -> Self {
        Self::default()
    }

    /// `apf_paper`: eqs. (8)–(12) and Sec. IV as written, with no value thresholds (every target
    /// with V > 0 attracts and is worth escaping for), plus Sec. V-A's rule: a target measured by
    /// a sensor model is worth nothing to every UAV carrying that model.
    pub fn paper() -> Self {
        PlannerParams {
            escape_min_value: 0.0,
            attraction_min_value: 0.0,
            value_zeroing: ValueZeroing::PerSensor,
            ..Self::default()
        }
    }

    /// Checks every field; errors name it under `path` (e.g. `planner.d0: must be > 0`).
    /// Every float field is at most `MAX_PLANNER_VALUE`, `escape_milestones` at most
    /// `MAX_ESCAPE_MILESTONES`.
    pub fn validate(&self, path: &str) -> Result<()> {
        let positive = [
            ("d0", self.d0),
            ("d0_uav", self.d0_uav),
            ("sigma", self.sigma),
            ("a", self.a),
            ("stall_time", self.stall_time),
            ("trap_radius", self.trap_radius),
            ("trap_time", self.trap_time),
            ("escape_margin", self.escape_margin),
            ("escape_connection_radius", self.escape_connection_radius),
            ("waypoint_tolerance", self.waypoint_tolerance),
            ("escape_timeout", self.escape_timeout),
        ];
        let non_negative = [
            ("eta1", self.eta1),
            ("eta_uav", self.eta_uav),
            ("eta2", self.eta2),
            ("damping", self.damping),
            ("gradient_threshold", self.gradient_threshold),
            ("stall_speed", self.stall_speed),
            ("escape_clearance", self.escape_clearance),
            ("escape_min_value", self.escape_min_value),
            ("attraction_min_value", self.attraction_min_value),
        ];
        let fail = |field: &str, message: String| Error::Scenario {
            path: format!("{path}.{field}"),
            message,
        };
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(fail(field, format!("must be > 0 and finite, got {v}")));
            }
        }
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(fail(field, format!("must be >= 0 and finite, got {v}")));
            }
        }
        for (field, v) in positive.into_iter().chain(non_negative) {
            if v > MAX_PLANNER_VALUE {
                return Err(fail(
                    field,
                    format!("must be at most {MAX_PLANNER_VALUE:e}, got {v}"),
                ));
            }
        }
        if self.escape_milestones > MAX_ESCAPE_MILESTONES {
            return Err(fail(
                "escape_milestones",
                format!(
                    "must be at most {MAX_ESCAPE_MILESTONES}, got {}",
                    self.escape_milestones
                ),
            ));
        }
        if self.escape_enabled && self.escape_milestones < 2 {
            return Err(fail(
                "escape_milestones",
                format!("must be >= 2, got {}", self.escape_milestones),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_errors_name_the_field() {
        PlannerParams::default().validate("planner").unwrap();
        let bad = PlannerParams {
            d0: -1.0,
            ..Default::default()
        };
        assert_eq!(
            bad.validate("planner").unwrap_err().to_string(),
            "planner.d0: must be > 0 and finite, got -1"
        );
    }

    #[test]
    fn the_paper_setting_has_no_thresholds_and_zeroes_per_sensor() {
        let paper = PlannerParams::paper();
        paper.validate("planner").unwrap();
        assert_eq!(paper.escape_min_value, 0.0);
        assert_eq!(paper.attraction_min_value, 0.0);
        assert_eq!(paper.value_zeroing, ValueZeroing::PerSensor);
        let reset = PlannerParams {
            escape_min_value: 1.0,
            attraction_min_value: 1.0,
            value_zeroing: ValueZeroing::PerUav,
            ..paper
        };
        assert_eq!(reset, PlannerParams::plus());
        let parsed: PlannerParams = toml::from_str("value_zeroing = \"per_sensor\"").unwrap();
        assert_eq!(parsed.value_zeroing, ValueZeroing::PerSensor);
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let err = toml::from_str::<PlannerParams>("eta1 = 1.0\netta2 = 3.0").unwrap_err();
        assert!(err.to_string().contains("etta2"), "{err}");
        let partial: PlannerParams = toml::from_str("eta2 = 3.0").unwrap();
        assert_eq!(partial.eta2, 3.0);
        assert_eq!(partial.d0, PlannerParams::default().d0);
    }
}
