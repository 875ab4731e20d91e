//! Validation of a [`Scenario`], which is also its compilation into the engine's objects
//! (geometries, sensor models): one pass, so a scenario that validates is one the world can run.
//! Each spec checks its own fields (`validate(path)`); this file runs them in order and the
//! checks across specs (UAVs and targets clear of the obstacles).
use parry3d_f64::na::Isometry3;
use parry3d_f64::query::intersection_test;

use super::field_error::{at, under};
use super::schema::{Scenario, SensorSpec, UavSpec};
use super::start_region::{StartObstacles, StartSampler};
use super::validate_uav::check_uav_overlaps;
use crate::geometry::{pose_at, BroadPhase, Geometry, Workspace};
use crate::info::SensorModel;
use crate::Result;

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
    let substeps = scenario.validate_steps()?;
    let workspace = scenario.workspace.validate("workspace")?;
    scenario.reward.validate("reward")?;
    scenario.budget.validate()?;
    scenario
        .observation
        .validate()
        .map_err(|e| under("observation", e))?;
    scenario.planner.validate("planner")?;
    scenario
        .communication
        .validate(&workspace, scenario.uavs.len())?;

    if scenario.uavs.is_empty() {
        return Err(at("uavs", "at least one UAV is required"));
    }
    let k = scenario.num_classes;
    let mut sensor_specs: Vec<&SensorSpec> = Vec::new();
    let mut sensors = Vec::new();
    let mut uav_sensor = Vec::new();
    let mut uav_bodies = Vec::new();
    let mut uav_fovs = Vec::new();
    for (i, uav) in scenario.uavs.iter().enumerate() {
        let path = format!("uavs[{i}]");
        uav.validate(&path, scenario.physics_dt)?;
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
        uav_bodies.push(uav.body(&path, &workspace)?);
        uav_fovs.push(
            uav.fov
                .geometry()
                .map_err(|e| under(&format!("{path}.fov"), e))?,
        );
    }
    check_uav_overlaps(&scenario.uavs)?;

    let (obstacle_shapes, obstacle_poses): (Vec<_>, Vec<_>) = scenario
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, obstacle)| obstacle.validate(&format!("obstacles[{i}]"), &workspace))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .unzip();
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

    let uav_starts = start_samplers(
        &scenario.uavs,
        &workspace,
        &StartObstacles {
            shapes: &obstacle_shapes,
            poses: &obstacle_poses,
        },
    )?;

    let target_shapes = scenario
        .targets
        .iter()
        .enumerate()
        .map(|(i, target)| target.validate(&format!("targets[{i}]"), k, &workspace, first_overlap))
        .collect::<Result<Vec<_>>>()?;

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
        substeps: substeps.per_decision,
        dwell_substeps: substeps.dwell,
    })
}

/// Per UAV, the sampler of its `start_region` (validated under `uavs[i].start_region`).
fn start_samplers(
    uavs: &[UavSpec],
    workspace: &Workspace,
    obstacles: &StartObstacles<'_>,
) -> Result<Vec<Option<StartSampler>>> {
    uavs.iter()
        .enumerate()
        .map(|(i, uav)| {
            uav.start_region
                .as_ref()
                .map(|region| {
                    let path = format!("uavs[{i}].start_region");
                    StartSampler::new(&path, region, uav.body_radius, workspace, obstacles)
                })
                .transpose()
        })
        .collect()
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
