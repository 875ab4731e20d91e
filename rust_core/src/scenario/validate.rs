//! Validation of a [`Scenario`], which is also its compilation into the engine's objects
//! (geometries, sensor models): one pass, so a scenario that validates is one the world can run.
use parry3d_f64::na::{Isometry3, Vector3};
use parry3d_f64::query::intersection_test;

use super::field_error::{at, under};
use super::schema::{
    FovSpec, MotionSpec, OutsideRangeSpec, Scenario, SensorSpec, ShapeSpec, UavSpec,
};
use super::start_region::{StartObstacles, StartSampler};
use crate::flight::{ActionHead, CommandKind, DynamicsMode};
use crate::geometry::{pose_at, BroadPhase, Geometry, Workspace};
use crate::info::{OutsideRange, SensorModel, MAX_CLASSES};
use crate::{Error, Result};

fn finite_positive(path: &str, value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        return Err(at(path, format!("must be finite and > 0, got {value}")));
    }
    Ok(())
}

fn finite_non_negative(path: &str, value: f64) -> Result<()> {
    if !(value.is_finite() && value >= 0.0) {
        return Err(at(path, format!("must be finite and >= 0, got {value}")));
    }
    Ok(())
}

fn finite_vector(path: &str, values: &[f64]) -> Result<()> {
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(at(format!("{path}[{k}]"), "must be finite"));
    }
    Ok(())
}

impl ShapeSpec {
    /// The parry geometry of this shape (errors name the shape's fields).
    pub fn geometry(&self) -> Result<Geometry> {
        match *self {
            ShapeSpec::Ball { radius } => Geometry::ball(radius, Vector3::zeros()),
            ShapeSpec::Cuboid { half_extents } => {
                Geometry::cuboid(Vector3::from(half_extents), Vector3::zeros())
            }
            ShapeSpec::Cylinder {
                radius,
                half_height,
            } => Geometry::cylinder(radius, half_height),
            ShapeSpec::Capsule {
                radius,
                half_height,
            } => Geometry::capsule(radius, half_height),
            ShapeSpec::Wall {
                length,
                thickness,
                height,
            } => {
                for (field, value) in [
                    ("length", length),
                    ("thickness", thickness),
                    ("height", height),
                ] {
                    if !(value.is_finite() && value > 0.0) {
                        return Err(Error::param(
                            field,
                            format!("must be finite and > 0, got {value}"),
                        ));
                    }
                }
                Geometry::cuboid(
                    Vector3::new(0.5 * length, 0.5 * thickness, 0.5 * height),
                    Vector3::zeros(),
                )
            }
        }
    }
}

impl FovSpec {
    /// The parry geometry of this FOV in the body frame.
    pub fn geometry(&self) -> Result<Geometry> {
        match *self {
            FovSpec::Cone { half_angle, range } => Geometry::downward_cone(half_angle, range),
            FovSpec::Ball { radius, center } => Geometry::ball(radius, Vector3::from(center)),
            FovSpec::Box {
                half_extents,
                center,
            } => Geometry::cuboid(Vector3::from(half_extents), Vector3::from(center)),
            FovSpec::Frustum {
                half_angle_x,
                half_angle_y,
                near,
                range,
            } => Geometry::downward_frustum(half_angle_x, half_angle_y, near, range),
        }
    }
}

impl SensorSpec {
    /// The likelihood model of this sensor over `num_classes` classes.
    pub fn model(&self, num_classes: usize) -> Result<SensorModel> {
        match self {
            SensorSpec::Gaussian { sigma } => SensorModel::gaussian(*sigma, num_classes),
            SensorSpec::RangeLimited {
                lo,
                hi,
                sigma,
                outside,
            } => {
                let mode = match outside {
                    OutsideRangeSpec::Confined => OutsideRange::Confined,
                    OutsideRangeSpec::Uniform => OutsideRange::Uniform,
                    OutsideRangeSpec::Symbol => OutsideRange::Symbol,
                };
                SensorModel::range_limited(*lo, *hi, *sigma, num_classes, mode)
            }
            SensorSpec::Table { matrix } => {
                if matrix.len() != num_classes {
                    return Err(Error::param(
                        "matrix",
                        format!("has {} rows, num_classes is {num_classes}", matrix.len()),
                    ));
                }
                SensorModel::table(matrix)
            }
        }
    }
}

/// Checks the pose of the target or obstacle at `path` and builds its shape, which must lie
/// inside the workspace there.
fn placed_object(
    path: &str,
    position: [f64; 3],
    yaw: f64,
    shape: &ShapeSpec,
    workspace: &Workspace,
) -> Result<(Geometry, Isometry3<f64>)> {
    finite_vector(&format!("{path}.position"), &position)?;
    if !yaw.is_finite() {
        return Err(at(format!("{path}.yaw"), "must be finite"));
    }
    let geometry = shape
        .geometry()
        .map_err(|e| under(&format!("{path}.shape"), e))?;
    let pose = pose_at(position, yaw);
    if !workspace.contains_aabb(&geometry.aabb(&pose)) {
        return Err(at(
            format!("{path}.position"),
            "must keep the whole shape inside the workspace",
        ));
    }
    Ok((geometry, pose))
}

/// A validated scenario turned into the engine's objects, in scenario order.
#[derive(Debug, Clone)]
pub(crate) struct Compiled {
    pub workspace: Workspace,
    /// Distinct sensor models (UAVs with equal sensor specs share one).
    pub sensors: Vec<SensorModel>,
    /// Index into `sensors` per UAV.
    pub uav_sensor: Vec<usize>,
    pub uav_bodies: Vec<Geometry>,
    pub uav_fovs: Vec<Geometry>,
    pub target_shapes: Vec<Geometry>,
    pub obstacle_shapes: Vec<Geometry>,
    /// Obstacle poses at the start of an episode, in scenario order.
    pub obstacle_start_poses: Vec<Isometry3<f64>>,
    /// Per UAV, the sampler of its `start_region` (none: it starts at `position`, `yaw`).
    pub uav_starts: Vec<Option<StartSampler>>,
    /// Number of physics sub-steps per decision.
    pub substeps: u32,
    /// Number of sub-steps a target must stay measurable (dwell time, rounded up; at least 1).
    pub dwell_substeps: u32,
}

/// Validates `scenario` and builds its engine objects; errors name the field path.
pub(crate) fn compile(scenario: &Scenario) -> Result<Compiled> {
    super::limits::check_counts(scenario)?;
    let k = scenario.num_classes;
    if !(2..=MAX_CLASSES).contains(&k) {
        return Err(at(
            "num_classes",
            format!("must be in 2..={MAX_CLASSES}, got {k}"),
        ));
    }
    finite_positive("decision_period", scenario.decision_period)?;
    finite_positive("physics_dt", scenario.physics_dt)?;
    let ratio = scenario.decision_period / scenario.physics_dt;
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
    finite_non_negative("dwell_time", scenario.dwell_time)?;
    finite_non_negative("entropy_threshold", scenario.entropy_threshold)?;
    // Whole sub-steps, rounded up (a hair of tolerance so 0.5 / 0.005 stays 100).
    let dwell_substeps = ((scenario.dwell_time / scenario.physics_dt) - 1e-9)
        .ceil()
        .max(1.0);

    let ws = &scenario.workspace;
    finite_vector("workspace.min", &ws.min)?;
    finite_vector("workspace.max", &ws.max)?;
    for axis in 0..3 {
        if ws.min[axis] >= ws.max[axis] {
            return Err(at(
                format!("workspace.max[{axis}]"),
                format!(
                    "must be > workspace.min[{axis}] ({}), got {}",
                    ws.min[axis], ws.max[axis]
                ),
            ));
        }
    }
    let workspace = Workspace::new(ws.min, ws.max);

    let reward = &scenario.reward;
    if !(0.0..=1.0).contains(&reward.team_share) {
        return Err(at(
            "reward.team_share",
            format!("must be in [0, 1], got {}", reward.team_share),
        ));
    }
    finite_non_negative("reward.distance_penalty", reward.distance_penalty)?;
    finite_non_negative("reward.energy_penalty", reward.energy_penalty)?;
    finite_non_negative("reward.collision_penalty", reward.collision_penalty)?;
    scenario.budget.validate()?;
    scenario
        .observation
        .validate()
        .map_err(|e| under("observation", e))?;

    scenario.planner.validate("planner")?;
    super::communication::check_communication(scenario)?;

    if scenario.uavs.is_empty() {
        return Err(at("uavs", "at least one UAV is required"));
    }
    let mut sensor_specs: Vec<&SensorSpec> = Vec::new();
    let mut sensors = Vec::new();
    let mut uav_sensor = Vec::new();
    let mut uav_bodies = Vec::new();
    let mut uav_fovs = Vec::new();
    for (i, uav) in scenario.uavs.iter().enumerate() {
        let path = format!("uavs[{i}]");
        finite_vector(&format!("{path}.position"), &uav.position)?;
        if !uav.yaw.is_finite() {
            return Err(at(format!("{path}.yaw"), "must be finite"));
        }
        if uav.command == CommandKind::ThrustTorque && uav.dynamics == DynamicsMode::Kinematic {
            return Err(at(
                format!("{path}.command"),
                "thrust_torque needs dynamics = \"full\" (the kinematic model has no thrust)",
            ));
        }
        if uav.action == ActionHead::TrackedVelocity && uav.command == CommandKind::ThrustTorque {
            return Err(at(
                format!("{path}.action"),
                "tracked_velocity drives accel, velocity or waypoint commands, not thrust_torque",
            ));
        }
        finite_positive(&format!("{path}.body_radius"), uav.body_radius)?;
        finite_non_negative(&format!("{path}.detection_range"), uav.detection_range)?;
        uav.airframe
            .validate()
            .map_err(|e| under(&format!("{path}.airframe"), e))?;
        crate::flight::check_physics_dt(&uav.airframe, uav.dynamics, scenario.physics_dt)
            .map_err(|e| at("physics_dt", format!("{} (for uavs[{i}].airframe)", e)))?;
        // The flight module's limit errors already name `limits.<field>`.
        uav.limits.validate().map_err(|e| under(&path, e))?;
        crate::flight::check_actuator_limits(&uav.airframe, &uav.limits)
            .map_err(|e| under(&path, e))?;
        let index = match sensor_specs.iter().position(|s| **s == uav.sensor) {
            Some(index) => index,
            None => {
                let model = uav
                    .sensor
                    .model(k)
                    .map_err(|e| under(&format!("{path}.sensor"), e))?;
                sensor_specs.push(&uav.sensor);
                sensors.push(model);
                sensors.len() - 1
            }
        };
        uav_sensor.push(index);
        let body =
            Geometry::ball(uav.body_radius, Vector3::zeros()).map_err(|e| under(&path, e))?;
        let pose = pose_at(uav.position, uav.yaw);
        let aabb = body.aabb(&pose);
        if !workspace.contains_aabb(&aabb) || aabb.mins.z <= workspace.ground() {
            return Err(at(
                format!("{path}.position"),
                "the UAV body must lie inside the workspace, above the ground",
            ));
        }
        uav_bodies.push(body);
        uav_fovs.push(
            uav.fov
                .geometry()
                .map_err(|e| under(&format!("{path}.fov"), e))?,
        );
    }
    for i in 0..scenario.uavs.len() {
        for j in 0..i {
            let (a, b) = (&scenario.uavs[i], &scenario.uavs[j]);
            let gap = (Vector3::from(a.position) - Vector3::from(b.position)).norm();
            if gap <= a.body_radius + b.body_radius {
                return Err(at(
                    format!("uavs[{i}].position"),
                    format!("overlaps uavs[{j}]"),
                ));
            }
        }
    }

    let mut obstacle_shapes = Vec::new();
    let mut obstacle_poses = Vec::new();
    for (i, obstacle) in scenario.obstacles.iter().enumerate() {
        let path = format!("obstacles[{i}]");
        let (shape, pose) = placed_object(
            &path,
            obstacle.position,
            obstacle.yaw,
            &obstacle.shape,
            &workspace,
        )?;
        match &obstacle.motion {
            MotionSpec::Static => {}
            MotionSpec::Bounce { velocity } => {
                finite_vector(&format!("{path}.motion.velocity"), velocity)?
            }
            MotionSpec::Waypoints { points, speed } => {
                finite_positive(&format!("{path}.motion.speed"), *speed)?;
                if points.is_empty() {
                    return Err(at(
                        format!("{path}.motion.points"),
                        "needs at least one point",
                    ));
                }
                for (w, point) in points.iter().enumerate() {
                    let point_path = format!("{path}.motion.points[{w}]");
                    finite_vector(&point_path, point)?;
                    if !workspace.contains_aabb(&shape.aabb(&pose_at(*point, obstacle.yaw))) {
                        return Err(at(
                            point_path,
                            "the obstacle must stay inside the workspace there",
                        ));
                    }
                }
            }
        }
        obstacle_shapes.push(shape);
        obstacle_poses.push(pose);
    }
    let obstacle_phase = BroadPhase::new(
        obstacle_shapes
            .iter()
            .zip(&obstacle_poses)
            .map(|(s, p)| s.aabb(p))
            .collect(),
    );
    let first_overlap = |shape: &Geometry, pose: &Isometry3<f64>| -> Option<usize> {
        let mut hits = Vec::new();
        obstacle_phase.overlaps_sorted(&shape.aabb(pose), &mut hits);
        hits.into_iter().find(|&j| {
            intersection_test(
                &obstacle_shapes[j].placed(&obstacle_poses[j]),
                obstacle_shapes[j].shape(),
                &shape.placed(pose),
                shape.shape(),
            )
            .unwrap_or(true)
        })
    };
    for (i, uav) in scenario.uavs.iter().enumerate() {
        if let Some(j) = first_overlap(&uav_bodies[i], &pose_at(uav.position, uav.yaw)) {
            return Err(at(
                format!("uavs[{i}].position"),
                format!("starts inside obstacles[{j}]"),
            ));
        }
    }

    let start_obstacles = StartObstacles {
        shapes: &obstacle_shapes,
        poses: &obstacle_poses,
    };
    let uav_starts = scenario
        .uavs
        .iter()
        .enumerate()
        .map(|(i, uav)| {
            uav.start_region
                .as_ref()
                .map(|region| {
                    let path = format!("uavs[{i}].start_region");
                    StartSampler::new(&path, region, uav.body_radius, &workspace, &start_obstacles)
                })
                .transpose()
        })
        .collect::<Result<Vec<_>>>()?;

    let mut target_shapes = Vec::new();
    for (i, target) in scenario.targets.iter().enumerate() {
        let path = format!("targets[{i}]");
        let (shape, pose) = placed_object(
            &path,
            target.position,
            target.yaw,
            &target.shape,
            &workspace,
        )?;
        if let Some(j) = first_overlap(&shape, &pose) {
            return Err(at(
                format!("{path}.position"),
                format!("overlaps obstacles[{j}]"),
            ));
        }
        if let Some(prior) = &target.prior {
            if prior.len() != k {
                return Err(at(
                    format!("{path}.prior"),
                    format!("has {} entries, num_classes is {k}", prior.len()),
                ));
            }
            crate::info::Belief::from_prior(prior).map_err(|e| under(&path, e))?;
        }
        if let Some(class) = target.true_class {
            if class < 1 || class > k as i64 {
                return Err(at(
                    format!("{path}.true_class"),
                    format!("must be in 1..={k}, got {class}"),
                ));
            }
            if let Some(prior) = &target.prior {
                if prior[(class - 1) as usize] <= 0.0 {
                    return Err(at(
                        format!("{path}.true_class"),
                        format!("class {class} has prior probability 0"),
                    ));
                }
            }
        }
        target_shapes.push(shape);
    }

    super::limits::check_observation_size(scenario)?;
    Ok(Compiled {
        workspace,
        sensors,
        uav_sensor,
        uav_bodies,
        uav_fovs,
        target_shapes,
        obstacle_shapes,
        obstacle_start_poses: obstacle_poses,
        uav_starts,
        substeps: substeps as u32,
        dwell_substeps: dwell_substeps as u32,
    })
}

impl Compiled {
    /// The start pose `([x, y, z], yaw)` of UAV `uav` (spec `spec`) for a new episode: drawn from
    /// `rng` in its start region, clear of the obstacles and of the `earlier` UAVs' bodies
    /// `(centre, radius)`; the fixed `position` and `yaw` when it has no region (no draw) or when
    /// every draw fails.
    pub(crate) fn start_pose(
        &self,
        uav: usize,
        spec: &UavSpec,
        rng: &mut rand_chacha::ChaCha8Rng,
        earlier: &[([f64; 3], f64)],
    ) -> ([f64; 3], f64) {
        let obstacles = StartObstacles {
            shapes: &self.obstacle_shapes,
            poses: &self.obstacle_start_poses,
        };
        self.uav_starts[uav]
            .as_ref()
            .and_then(|sampler| sampler.draw(rng, &obstacles, earlier))
            .unwrap_or((spec.position, spec.yaw))
    }
}

impl Scenario {
    /// Checks every field; the error names the first offending field path.
    pub fn validate(&self) -> Result<()> {
        compile(self).map(|_| ())
    }
}
