//! Building a world from its scenario and resetting it to the start of an episode.
use std::sync::Arc;

use parry3d_f64::na::{Isometry3, Vector3};

use super::beliefs::SharedBeliefs;
use super::contact::PairScratch;
use super::dwell::DwellTimer;
use super::episode_totals::EpisodeTotals;
use super::knowledge::Knowledge;
use super::motion::ObstacleMotion;
use super::state::{rebuild_moving_phase, Fixed, UavState, World};
use crate::flight::{ActionHead, CommandKind, DynamicsMode, Vehicle};
use crate::geometry::pose_at;
use crate::geometry::{BroadPhase, Geometry};
use crate::info::{sample_pmf_index, Belief};
use crate::scenario::{compile, under};
use crate::scenario::{MotionSpec, Scenario};
use crate::seeding::episode_rng;
use crate::{Error, Result};

fn isometry_translation(pose: &Isometry3<f64>) -> Vector3<f64> {
    pose.translation.vector
}

impl World {
    /// Validates the scenario (errors name the field path), builds every shape, sensor model and
    /// vehicle once, and resets with seed 0.
    pub fn new(scenario: Scenario) -> Result<World> {
        let compiled = compile(&scenario)?;
        let workspace = compiled.workspace;
        let (mut static_ids, mut moving_ids) = (Vec::new(), Vec::new());
        for (i, obstacle) in scenario.obstacles.iter().enumerate() {
            if obstacle.motion != MotionSpec::Static {
                moving_ids.push(i);
            } else {
                static_ids.push(i);
            }
        }
        let pose_of = |i: usize| pose_at(scenario.obstacles[i].position, scenario.obstacles[i].yaw);
        let static_shapes: Vec<Geometry> = static_ids
            .iter()
            .map(|&i| compiled.obstacle_shapes[i].clone())
            .collect();
        let static_poses: Vec<Isometry3<f64>> = static_ids.iter().map(|&i| pose_of(i)).collect();
        let static_phase = BroadPhase::new(
            static_shapes
                .iter()
                .zip(&static_poses)
                .map(|(s, p)| s.aabb(p))
                .collect(),
        );
        let moving_shapes: Vec<Geometry> = moving_ids
            .iter()
            .map(|&i| compiled.obstacle_shapes[i].clone())
            .collect();
        let moving_start: Vec<Isometry3<f64>> = moving_ids.iter().map(|&i| pose_of(i)).collect();
        let moving_half = moving_shapes
            .iter()
            .zip(&moving_start)
            .map(|(s, p)| s.aabb(p).half_extents())
            .collect();
        let target_poses: Vec<Isometry3<f64>> = scenario
            .targets
            .iter()
            .map(|t| pose_at(t.position, t.yaw))
            .collect();
        let target_phase = BroadPhase::new(
            compiled
                .target_shapes
                .iter()
                .zip(&target_poses)
                .map(|(s, p)| s.aabb(p))
                .collect(),
        );
        let k = scenario.num_classes;
        let priors = scenario
            .targets
            .iter()
            .map(|t| match &t.prior {
                Some(prior) => Belief::from_prior(prior),
                None => Belief::uniform(k),
            })
            .collect::<Result<Vec<_>>>()?;
        let initial_beliefs = SharedBeliefs::new(priors, &compiled.sensors)?;
        let vehicles = scenario
            .uavs
            .iter()
            .enumerate()
            .map(|(i, u)| {
                Vehicle::new(
                    u.airframe.clone(),
                    u.limits.clone(),
                    u.dynamics,
                    scenario.physics_dt,
                )
                .map_err(|e| under(&format!("uavs[{i}]"), e))
            })
            .collect::<Result<Vec<_>>>()?;
        let uavs = vehicles
            .iter()
            .zip(&scenario.uavs)
            .map(|(v, spec)| UavState {
                vehicle: v.clone(),
                configuration: [0.0; 4],
                pose: Isometry3::identity(),
                command: spec.command,
                alive: true,
                collision: None,
                dwell: DwellTimer::default(),
                distance_flown: 0.0,
                information_gain: 0.0,
                measurements: 0,
            })
            .collect();
        let fixed = Fixed {
            compiled,
            workspace,
            static_ids,
            static_shapes,
            static_poses,
            static_phase,
            moving_ids,
            moving_shapes,
            moving_start,
            moving_half,
            target_poses,
            target_phase,
            initial_beliefs: initial_beliefs.clone(),
            vehicles,
            scenario_toml: scenario.to_toml()?,
        };
        let num_targets = scenario.targets.len();
        let mut world = World {
            uavs,
            moving_poses: Vec::new(),
            moving_motion: Vec::new(),
            moving_phase: BroadPhase::default(),
            target_known: Vec::new(),
            obstacle_known: Vec::new(),
            true_classes: vec![1; num_targets],
            beliefs: initial_beliefs,
            measured_by: Vec::new(),
            measurements: 0,
            redundant_measurements: 0,
            totals: EpisodeTotals::default(),
            last_rewards: Vec::new(),
            knowledge: scenario.communication.per_uav().then(|| {
                let r = scenario.uavs.len();
                let nodes = r + usize::from(scenario.communication.ground_station.is_some());
                Box::new(Knowledge::new(r, nodes, num_targets))
            }),
            rng: episode_rng(0, 0),
            steps: 0,
            terminated: false,
            truncated: false,
            scratch: Vec::new(),
            scratch_completed: Vec::new(),
            scratch_in_view: Vec::new(),
            scratch_starts: Vec::new(),
            pair_scratch: PairScratch::default(),
            scenario: Arc::new(scenario),
            fixed: Arc::new(fixed),
        };
        world.reset(0);
        Ok(world)
    }

    /// Starts a new episode from `seed` (generator `(seed, 0)`, see [`episode_rng`]).
    pub fn reset(&mut self, seed: u64) {
        self.reset_indexed(seed, 0);
    }

    /// Starts a new episode with the generator `episode_rng(seed, env_index)` (for batches).
    ///
    /// The generator is consumed in this order: first one uniform per target without a fixed
    /// `true_class` (drawn from its prior by inverting the CDF), then the start pose of every UAV
    /// with a `start_region` in UAV order (rejection sampling, see `StartRegionSpec`), then the
    /// physics (process noise) and the readings as the episode runs. UAVs go to their start
    /// poses with their command kinds (overrides by [`set_command_kind`](Self::set_command_kind)
    /// are kept), obstacles to their start, discovery flags and beliefs to the scenario's.
    pub fn reset_indexed(&mut self, seed: u64, env_index: u64) {
        let scenario = Arc::clone(&self.scenario);
        let fixed = Arc::clone(&self.fixed);
        self.rng = episode_rng(seed, env_index);
        for (i, target) in scenario.targets.iter().enumerate() {
            self.true_classes[i] = match target.true_class {
                Some(class) => class,
                None => {
                    let prior = fixed.initial_beliefs.belief(i).probabilities();
                    sample_pmf_index(prior, &mut self.rng) as i64 + 1
                }
            };
        }
        self.scratch_starts.clear();
        for (i, (uav, spec)) in self.uavs.iter_mut().zip(&scenario.uavs).enumerate() {
            let (position, yaw) =
                fixed
                    .compiled
                    .start_pose(i, spec, &mut self.rng, &self.scratch_starts);
            self.scratch_starts.push((position, spec.body_radius));
            uav.vehicle = fixed.vehicles[i].clone();
            uav.vehicle.reset(Vector3::from(position), yaw);
            uav.refresh_pose();
            uav.alive = true;
            uav.collision = None;
            uav.dwell.clear();
            uav.distance_flown = 0.0;
            uav.information_gain = 0.0;
            uav.measurements = 0;
        }
        // In place (clone_from, clear + extend): an auto-reset allocates nothing.
        self.moving_poses.clone_from(&fixed.moving_start);
        self.moving_motion.clear();
        self.moving_motion
            .extend(
                fixed
                    .moving_ids
                    .iter()
                    .zip(&fixed.moving_start)
                    .map(|(&i, start)| {
                        ObstacleMotion::new(
                            &scenario.obstacles[i].motion,
                            isometry_translation(start),
                        )
                    }),
            );
        rebuild_moving_phase(&self.fixed, &self.moving_poses, &mut self.moving_phase);
        self.target_known.clear();
        self.target_known
            .extend(scenario.targets.iter().map(|t| t.known));
        self.obstacle_known.clear();
        self.obstacle_known
            .extend(scenario.obstacles.iter().map(|o| o.known));
        self.beliefs.clone_from(&fixed.initial_beliefs);
        self.measured_by.clear();
        self.measured_by
            .resize(scenario.uavs.len() * scenario.targets.len(), false);
        self.measurements = 0;
        self.redundant_measurements = 0;
        self.reset_step_totals();
        if let Some(knowledge) = self.knowledge.as_deref_mut() {
            let nodes = knowledge.num_nodes();
            knowledge.reset(nodes, scenario.targets.len());
        }
        self.form_links();
        self.steps = 0;
        self.terminated = false;
        self.truncated = false;
        self.update_episode_end();
    }

    /// Overrides the action type of UAV `uav` (kept across resets).
    pub fn set_command_kind(&mut self, uav: usize, kind: CommandKind) -> Result<()> {
        self.check_uav(uav)?;
        if kind == CommandKind::ThrustTorque
            && self.uavs[uav].vehicle.mode() == DynamicsMode::Kinematic
        {
            return Err(Error::param(
                "kind",
                format!(
                    "uav_{uav} flies the kinematic model, which takes no thrust_torque commands"
                ),
            ));
        }
        if kind == CommandKind::ThrustTorque
            && self.scenario.uavs[uav].action == ActionHead::TrackedVelocity
        {
            return Err(Error::param(
                "kind",
                format!("uav_{uav} has the tracked_velocity action head, which drives no thrust_torque commands"),
            ));
        }
        self.uavs[uav].command = kind;
        Ok(())
    }
}
