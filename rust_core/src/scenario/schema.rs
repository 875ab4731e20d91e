use serde::{Deserialize, Serialize};

use super::observation_config::ObservationConfig;
use crate::flight::{
    ActionHead, AirframeParams, CommandKind, CommandLimits, DynamicsMode, DEFAULT_PHYSICS_DT,
};
use crate::planner::PlannerParams;

use super::budget::BudgetSpec;
use super::communication::CommunicationSpec;
use super::start_region::StartRegionSpec;

/// A complete world description. Every field has a default except `uavs` (at least one UAV is
/// required); units are SI, angles in radians.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Free-form name. Default `"custom"`.
    pub name: String,
    /// Free-form description. Default empty.
    pub description: String,
    /// Number of target classes K (classes are `1..=K`). Default 256.
    pub num_classes: usize,
    /// Agent decision period, s: one env step. Default 0.1.
    pub decision_period: f64,
    /// Physics integration step, s; `decision_period / physics_dt` must be an integer (the number
    /// of sub-steps per decision). Default: the flight module's `DEFAULT_PHYSICS_DT` (0.005).
    pub physics_dt: f64,
    /// Time a target must stay measurable before a measurement is taken (the paper's measuring
    /// mode), s; counted in whole physics sub-steps, rounded up. Default 0.5.
    pub dwell_time: f64,
    /// Whether a UAV may measure the same target again (otherwise once per UAV and target, and its
    /// own information value for that target is 0 afterwards, as in the paper). Default false.
    pub allow_remeasurement: bool,
    /// Episode length limit in decision steps (truncation); 0 means no limit. Default 1000. The
    /// whole `u64` range is accepted (above `i64::MAX`, TOML's limit, as a decimal string).
    #[serde(serialize_with = "super::strict::serialize_u64")]
    pub max_steps: u64,
    /// The episode terminates when the targets' total entropy is at or below this, bits.
    /// Default 0.0 (only when no UAV can gain information any more).
    pub entropy_threshold: f64,
    /// The bounded workspace. Default `[0, 0, 0]`–`[100, 100, 30]` m.
    pub workspace: WorkspaceSpec,
    /// Reward weights read by the env. Defaults in [`RewardSpec`].
    pub reward: RewardSpec,
    /// Per-UAV budgets (distance flown). Defaults in [`BudgetSpec`]: none.
    pub budget: BudgetSpec,
    /// APF planner gains and thresholds (eq. (10)-(12), Sec. IV): the planner's own
    /// [`PlannerParams`], so the planner and the scenario share one schema.
    pub planner: PlannerParams,
    /// Observation slot counts read by the env. Defaults in [`ObservationConfig`].
    pub observation: ObservationConfig,
    /// Who knows what, and the radio between the UAVs. Defaults in [`CommunicationSpec`]: the
    /// paper's central station.
    pub communication: CommunicationSpec,
    /// The UAVs, agents `uav_0 …` in this order. Required, at least one.
    pub uavs: Vec<UavSpec>,
    /// The targets, `target_0 …` in this order. Default none.
    pub targets: Vec<TargetSpec>,
    /// Fixed and moving obstacles. Default none.
    pub obstacles: Vec<ObstacleSpec>,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: "custom".into(),
            description: String::new(),
            num_classes: 256,
            decision_period: 0.1,
            physics_dt: DEFAULT_PHYSICS_DT,
            dwell_time: 0.5,
            allow_remeasurement: false,
            max_steps: 1000,
            entropy_threshold: 0.0,
            workspace: WorkspaceSpec::default(),
            reward: RewardSpec::default(),
            budget: BudgetSpec::default(),
            planner: PlannerParams::default(),
            observation: ObservationConfig::default(),
            communication: CommunicationSpec::default(),
            uavs: Vec::new(),
            targets: Vec::new(),
            obstacles: Vec::new(),
        }
    }
}

/// The workspace box; its lower z face is the ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorkspaceSpec {
    /// Lower corner, m. Default `[0, 0, 0]`.
    pub min: [f64; 3],
    /// Upper corner, m. Default `[100, 100, 30]`.
    pub max: [f64; 3],
}

impl Default for WorkspaceSpec {
    fn default() -> Self {
        WorkspaceSpec {
            min: [0.0, 0.0, 0.0],
            max: [100.0, 100.0, 30.0],
        }
    }
}

/// Reward weights (docs/environments.md). The env computes, per agent and step:
/// `(1 − team_share) · own_bits + team_share · team_bits / r − distance_penalty · metres −
/// energy_penalty · thrust_impulse − collision_penalty · collided`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardSpec {
    /// Fraction of the reward taken from the team's information gain, in [0, 1]. Default 0.
    pub team_share: f64,
    /// Penalty per metre flown, reward units / m. Default 0.
    pub distance_penalty: f64,
    /// Penalty per unit of thrust impulse ∫ u_f dt, reward units / (N·s). Default 0.
    pub energy_penalty: f64,
    /// Penalty for the step in which the agent collides, reward units. Default 10.
    pub collision_penalty: f64,
}

impl Default for RewardSpec {
    fn default() -> Self {
        RewardSpec {
            team_share: 0.0,
            distance_penalty: 0.0,
            energy_penalty: 0.0,
            collision_penalty: 10.0,
        }
    }
}

/// One UAV: start pose, airframe, sensor and FOV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavSpec {
    /// Start position (centre of the body), m. Default `[5, 5, 5]`.
    pub position: [f64; 3],
    /// Start yaw, rad. Default 0.
    pub yaw: f64,
    /// Region the start pose is drawn from at every reset (see [`StartRegionSpec`]); when
    /// absent the UAV starts at `position` with `yaw` in every episode. `position` must still be
    /// a valid start: it is the fallback when no draw is free. Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_region: Option<StartRegionSpec>,
    /// Action type: `accel`, `velocity`, `waypoint` or `thrust_torque`. Default `accel`.
    pub command: CommandKind,
    /// What the UAV's env action means: `command` (a normalised command of kind `command`) or
    /// `tracked_velocity` (a normalised desired velocity and yaw rate, tracked by the reference
    /// policies' loop into a `command` of that kind; not with `thrust_torque`). Default `command`.
    pub action: ActionHead,
    /// `full` (eq. (1) + controller) or `kinematic` (eq. (2)). Default `full`.
    pub dynamics: DynamicsMode,
    /// Radius of the ball that is the UAV's collision body, m. Default 0.25.
    pub body_radius: f64,
    /// Distance within which the UAV discovers unknown targets and obstacles, m. Default 15.
    pub detection_range: f64,
    /// Measurement model p(z | x). Default `gaussian` with σ = 5.
    pub sensor: SensorSpec,
    /// Field of view, fixed in the (gimbal-stabilised, yaw-only) body frame. Default a downward
    /// cone of half-angle 0.5 rad and range 20 m.
    pub fov: FovSpec,
    /// Airframe parameters (defaults: a Crazyflie-class quadrotor, `AirframeParams`).
    pub airframe: AirframeParams,
    /// Limits scaling normalised actions to physical commands (defaults: `CommandLimits`).
    pub limits: CommandLimits,
}

impl Default for UavSpec {
    fn default() -> Self {
        UavSpec {
            position: [5.0, 5.0, 5.0],
            yaw: 0.0,
            start_region: None,
            command: CommandKind::Accel,
            action: ActionHead::Command,
            dynamics: DynamicsMode::Full,
            body_radius: 0.25,
            detection_range: 15.0,
            sensor: SensorSpec::Gaussian { sigma: 5.0 },
            fov: FovSpec::Cone {
                half_angle: 0.5,
                range: 20.0,
            },
            airframe: AirframeParams::default(),
            limits: CommandLimits::default(),
        }
    }
}

/// What a `range_limited` sensor reads for classes outside `[lo, hi]` (see `info::OutsideRange`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsideRangeSpec {
    /// Readings only in `[lo, hi]`, uniform there for outside classes.
    #[default]
    Confined,
    /// Readings over `1..=K`, uniform for outside classes.
    Uniform,
    /// `[lo, hi]` plus an explicit out-of-range reading 0.
    Symbol,
}

/// A sensor model (eq. (3)), selected by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SensorSpec {
    /// Reading centred on the class with std `sigma` (classes), over `1..=K`.
    Gaussian {
        /// Standard deviation, classes (> 0).
        sigma: f64,
    },
    /// Precise (std `sigma`) for classes in `[lo, hi]`; `outside` (default `confined`) says what
    /// other classes read.
    RangeLimited {
        /// Lowest precisely read class.
        lo: i64,
        /// Highest precisely read class.
        hi: i64,
        /// Standard deviation inside `[lo, hi]`, classes (> 0).
        sigma: f64,
        /// What classes outside `[lo, hi]` read.
        #[serde(default)]
        outside: OutsideRangeSpec,
    },
    /// Explicit confusion matrix: `matrix[x − 1][j] = p(z = j + 1 | x)`, K rows each summing to 1.
    Table {
        /// K rows of K reading probabilities, each row summing to 1.
        matrix: Vec<Vec<f64>>,
    },
}

/// A field of view in the body frame (x forward, z up; the sensor origin is the body origin),
/// selected by `shape`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum FovSpec {
    /// Downward cone: apex at the sensor, half-angle `half_angle` rad, cut at depth `range` m.
    Cone {
        /// Half-angle, rad.
        half_angle: f64,
        /// Depth, m.
        range: f64,
    },
    /// Ball of `radius` m centred at `center` (body frame, m; default `[0, 0, 0]`).
    Ball {
        /// Radius, m.
        radius: f64,
        /// Centre in the body frame, m.
        #[serde(default)]
        center: [f64; 3],
    },
    /// Box of `half_extents` m centred at `center` (body frame, m).
    Box {
        /// Half-sizes along the body axes, m.
        half_extents: [f64; 3],
        /// Centre in the body frame, m.
        #[serde(default)]
        center: [f64; 3],
    },
    /// Downward rectangular frustum: half-angles about the body y (`half_angle_x`) and x
    /// (`half_angle_y`) axes, rad, between depths `near` (default 0) and `range` m.
    Frustum {
        /// Half-angle about the body y axis, rad.
        half_angle_x: f64,
        /// Half-angle about the body x axis, rad.
        half_angle_y: f64,
        /// Near depth, m.
        #[serde(default)]
        near: f64,
        /// Far depth, m.
        range: f64,
    },
}

/// A solid shape for targets and obstacles, in the object's frame (centred on its position,
/// turned by its yaw), selected by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Ball of `radius` m.
    Ball {
        /// Radius, m.
        radius: f64,
    },
    /// Box of `half_extents` m.
    Cuboid {
        /// Half-sizes along the object's axes, m.
        half_extents: [f64; 3],
    },
    /// Vertical cylinder of `radius` m and `half_height` m.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Half-height, m.
        half_height: f64,
    },
    /// Vertical capsule: segment of half-length `half_height` m swept by `radius` m.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Half-length of the segment, m.
        half_height: f64,
    },
    /// Wall: a box `length` m along the object's x axis, `thickness` m along y, `height` m along z
    /// (centred on the position like every shape).
    Wall {
        /// Along x, m.
        length: f64,
        /// Along y, m.
        thickness: f64,
        /// Along z, m.
        height: f64,
    },
}

/// A target: geometry, pose, class and prior.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TargetSpec {
    /// Centre, m. Required in practice (default `[50, 50, 0.5]`).
    pub position: [f64; 3],
    /// Yaw, rad. Default 0.
    pub yaw: f64,
    /// Geometry. Default a ball of radius 0.5 m.
    pub shape: ShapeSpec,
    /// True class in `1..=K`; when absent it is drawn from the prior at every reset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub true_class: Option<i64>,
    /// Prior PMF over the K classes; when absent, uniform.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prior: Option<Vec<f64>>,
    /// Known a priori (otherwise discovered when a UAV comes within its detection range).
    /// Default true.
    pub known: bool,
}

impl Default for TargetSpec {
    fn default() -> Self {
        TargetSpec {
            position: [50.0, 50.0, 0.5],
            yaw: 0.0,
            shape: ShapeSpec::Ball { radius: 0.5 },
            true_class: None,
            prior: None,
            known: true,
        }
    }
}

/// An obstacle: geometry, initial pose, motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Initial centre, m. Default `[50, 50, 5]`.
    pub position: [f64; 3],
    /// Yaw, rad (kept while moving). Default 0.
    pub yaw: f64,
    /// Geometry. Default a 1 m cube (half-extents 0.5 m).
    pub shape: ShapeSpec,
    /// Motion. Default `static`.
    pub motion: MotionSpec,
    /// Known a priori (otherwise discovered within a UAV's detection range). Default true.
    pub known: bool,
}

impl Default for ObstacleSpec {
    fn default() -> Self {
        ObstacleSpec {
            position: [50.0, 50.0, 5.0],
            yaw: 0.0,
            shape: ShapeSpec::Cuboid {
                half_extents: [0.5, 0.5, 0.5],
            },
            motion: MotionSpec::Static,
            known: true,
        }
    }
}

/// How an obstacle moves, selected by `kind`. Moving obstacles pass through fixed ones (they
/// model e.g. vehicles on other levels); they collide with UAVs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionSpec {
    /// Never moves.
    #[default]
    Static,
    /// Constant `velocity` (m/s), reflected off the workspace faces (its bounding box bounces).
    Bounce {
        /// m/s, world frame.
        velocity: [f64; 3],
    },
    /// Loops through `points` (m; the initial position is where it starts, then it heads to
    /// `points[0]`, …, back to the start) at `speed` m/s.
    Waypoints {
        /// Points visited in order, m.
        points: Vec<[f64; 3]>,
        /// m/s (> 0).
        speed: f64,
    },
}
