//! World snapshots: the complete episode state of a [`World`] as versioned bytes
//! ([`crate::snapshot`]), restorable in place (cheap branching for look-ahead planners) or into a
//! new world (pickling, another process).
//!
//! The scenario travels as its TOML text (its canonical, validated form); the episode state
//! (vehicles, controller/smoother state, beliefs and their caches, dwell counters, moving
//! obstacles, discovery flags, the generator, step counters) as serde structs. Derived data
//! (poses, broad phases, shapes, sensor matrices) is rebuilt from the scenario, never read from
//! the bytes, so restored state is checked against the world it goes into.
use parry3d_f64::na::Isometry3;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::state::rebuild_moving_phase;
use super::World;
use crate::flight::{CommandKind, DynamicsMode, Vehicle, VehicleMotion};
use crate::scenario::Scenario;
use crate::snapshot::{
    check_finite, check_len, check_unit, decode_with_tails, encode_with_tails, Kind,
};
use crate::world::{
    CollisionWith, DwellTimer, EpisodeTotals, ObstacleMotion, SharedBeliefs, WorldExtras,
};
use crate::{Error, Result};

/// The per-episode state of one UAV.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct UavSnapshot {
    motion: VehicleMotion,
    command: CommandKind,
    alive: bool,
    collision: Option<CollisionWith>,
    dwell: DwellTimer,
    distance_flown: f64,
    information_gain: f64,
    measurements: u32,
}

/// A world's episode state, without its scenario (a batch stores the scenario once).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct WorldState {
    uavs: Vec<UavSnapshot>,
    moving_poses: Vec<Isometry3<f64>>,
    moving_motion: Vec<ObstacleMotion>,
    target_known: Vec<bool>,
    obstacle_known: Vec<bool>,
    true_classes: Vec<i64>,
    beliefs: SharedBeliefs,
    measured_by: Vec<bool>,
    measurements: u64,
    rng: ChaCha8Rng,
    steps: u64,
    terminated: bool,
    truncated: bool,
}

/// [`WorldState`] borrowed from a world, for writing: the same fields in the same order, so the
/// same bytes, without copying the beliefs.
#[derive(Serialize)]
pub(crate) struct WorldStateRef<'a> {
    uavs: Vec<UavSnapshot>,
    moving_poses: &'a [Isometry3<f64>],
    moving_motion: &'a [ObstacleMotion],
    target_known: &'a [bool],
    obstacle_known: &'a [bool],
    true_classes: &'a [i64],
    beliefs: &'a SharedBeliefs,
    measured_by: &'a [bool],
    measurements: u64,
    rng: &'a ChaCha8Rng,
    steps: u64,
    terminated: bool,
    truncated: bool,
}

/// What [`World::snapshot`] writes (`S`: `&str`, borrowed from the bytes when reading; `String`
/// where the tests edit it; `W`: the state, borrowed when writing).
#[derive(Serialize, Deserialize)]
struct WorldSnapshot<S = String, W = WorldState> {
    scenario_toml: S,
    state: W,
}

/// A world's snapshot as read: the state, then its two tails (extras, episode totals).
type WorldSnapshotRead<'a> = (
    WorldSnapshot<&'a str>,
    Option<WorldExtras>,
    Option<EpisodeTotals>,
);

/// The scenario of a snapshot (its TOML re-validated); a bad one is a corrupt snapshot.
pub(crate) fn snapshot_scenario(toml: &str) -> Result<Scenario> {
    Scenario::from_toml(toml).map_err(|e| Error::Snapshot(format!("its scenario: {e}")))
}

impl World {
    /// The scenario as TOML text (computed once per world build).
    pub(crate) fn scenario_toml(&self) -> &str {
        &self.fixed.scenario_toml
    }

    /// The complete episode state as versioned bytes (see [`crate::snapshot`]): restoring them
    /// with [`restore`](Self::restore) or [`from_snapshot`](Self::from_snapshot) continues
    /// bit-identically under the same actions.
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        let snapshot = WorldSnapshot {
            scenario_toml: self.fixed.scenario_toml.as_str(),
            state: self.episode_state_ref(),
        };
        encode_with_tails(
            Kind::World,
            &snapshot,
            &self.episode_extras_ref(),
            self.episode_totals(),
        )
    }

    /// A new world in the state of `bytes` (from [`snapshot`](Self::snapshot)).
    /// Errors: [`Error::Snapshot`] (another format version, truncated or corrupted bytes, a state
    /// that does not fit its scenario).
    pub fn from_snapshot(bytes: &[u8]) -> Result<World> {
        let (snapshot, extras, totals): WorldSnapshotRead<'_> =
            decode_with_tails(Kind::World, bytes)?;
        let scenario = snapshot_scenario(snapshot.scenario_toml)?;
        let mut world = World::new(scenario).map_err(|e| Error::Snapshot(e.to_string()))?;
        world.set_episode_state_and_totals(snapshot.state, extras, totals)?;
        Ok(world)
    }

    /// Puts this world in the state of `bytes`. When the snapshot's scenario is this world's, only
    /// the episode state is replaced (no shape, sensor or vehicle is rebuilt); otherwise the world
    /// becomes one of the snapshot's scenario. Errors as [`from_snapshot`](Self::from_snapshot),
    /// and then the world is left as it was.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        // The scenario text is read in place from `bytes` (no copy to compare it).
        let (snapshot, extras, totals): WorldSnapshotRead<'_> =
            decode_with_tails(Kind::World, bytes)?;
        if snapshot.scenario_toml == self.fixed.scenario_toml {
            return self.set_episode_state_and_totals(snapshot.state, extras, totals);
        }
        let scenario = snapshot_scenario(snapshot.scenario_toml)?;
        let mut world = World::new(scenario).map_err(|e| Error::Snapshot(e.to_string()))?;
        world.set_episode_state_and_totals(snapshot.state, extras, totals)?;
        *self = world;
        Ok(())
    }

    fn uav_snapshots(&self) -> Vec<UavSnapshot> {
        self.uavs
            .iter()
            .map(|u| UavSnapshot {
                motion: u.vehicle.motion(),
                command: u.command,
                alive: u.alive,
                collision: u.collision,
                dwell: u.dwell.clone(),
                distance_flown: u.distance_flown,
                information_gain: u.information_gain,
                measurements: u.measurements,
            })
            .collect()
    }

    /// The episode state (no scenario) borrowed for writing (see [`WorldStateRef`]).
    pub(crate) fn episode_state_ref(&self) -> WorldStateRef<'_> {
        WorldStateRef {
            uavs: self.uav_snapshots(),
            moving_poses: &self.moving_poses,
            moving_motion: &self.moving_motion,
            target_known: &self.target_known,
            obstacle_known: &self.obstacle_known,
            true_classes: &self.true_classes,
            beliefs: &self.beliefs,
            measured_by: &self.measured_by,
            measurements: self.measurements,
            rng: &self.rng,
            steps: self.steps,
            terminated: self.terminated,
            truncated: self.truncated,
        }
    }

    /// The episode state (no scenario), as a copy.
    #[cfg(test)]
    pub(crate) fn episode_state(&self) -> WorldState {
        WorldState {
            uavs: self.uav_snapshots(),
            moving_poses: self.moving_poses.clone(),
            moving_motion: self.moving_motion.clone(),
            target_known: self.target_known.clone(),
            obstacle_known: self.obstacle_known.clone(),
            true_classes: self.true_classes.clone(),
            beliefs: self.beliefs.clone(),
            measured_by: self.measured_by.clone(),
            measurements: self.measurements,
            rng: self.rng.clone(),
            steps: self.steps,
            terminated: self.terminated,
            truncated: self.truncated,
        }
    }

    /// Checks `state` against this world's scenario, installs it (entropies recomputed), and
    /// checks the invariants that follow from the installed state (end flags, live UAVs inside
    /// the workspace). On error the world is as it was: the state is moved in by swapping, and
    /// swapped out again when a check of the installed state fails (no copy either way).
    pub(crate) fn set_episode_state(
        &mut self,
        mut state: WorldState,
        extras: Option<WorldExtras>,
    ) -> Result<()> {
        let mut vehicles = self.check_episode_state(&mut state)?;
        self.swap_episode_state(&mut state, &mut vehicles);
        let mut extras = extras.unwrap_or_default();
        let installed = self
            .check_installed_state()
            .and_then(|()| self.check_episode_extras(&mut extras));
        match installed {
            Ok(()) => self.install_episode_extras(extras),
            Err(_) => self.swap_episode_state(&mut state, &mut vehicles),
        }
        installed
    }

    /// Exchanges the world's episode state with `state` (`vehicles`: the UAVs' vehicles in
    /// `state`'s motion), then rebuilds what follows from it (poses, moving broad phase).
    /// Twice is the identity.
    fn swap_episode_state(&mut self, state: &mut WorldState, vehicles: &mut [Vehicle]) {
        use std::mem::swap;
        for ((uav, saved), vehicle) in self.uavs.iter_mut().zip(&mut state.uavs).zip(vehicles) {
            swap(&mut uav.vehicle, vehicle);
            uav.refresh_pose();
            swap(&mut uav.command, &mut saved.command);
            swap(&mut uav.alive, &mut saved.alive);
            swap(&mut uav.collision, &mut saved.collision);
            swap(&mut uav.dwell, &mut saved.dwell);
            swap(&mut uav.distance_flown, &mut saved.distance_flown);
            swap(&mut uav.information_gain, &mut saved.information_gain);
            swap(&mut uav.measurements, &mut saved.measurements);
        }
        swap(&mut self.moving_poses, &mut state.moving_poses);
        swap(&mut self.moving_motion, &mut state.moving_motion);
        rebuild_moving_phase(&self.fixed, &self.moving_poses, &mut self.moving_phase);
        swap(&mut self.target_known, &mut state.target_known);
        swap(&mut self.obstacle_known, &mut state.obstacle_known);
        swap(&mut self.true_classes, &mut state.true_classes);
        swap(&mut self.beliefs, &mut state.beliefs);
        swap(&mut self.measured_by, &mut state.measured_by);
        swap(&mut self.measurements, &mut state.measurements);
        swap(&mut self.rng, &mut state.rng);
        swap(&mut self.steps, &mut state.steps);
        swap(&mut self.terminated, &mut state.terminated);
        swap(&mut self.truncated, &mut state.truncated);
    }

    /// The invariants of an installed state: every live UAV inside the workspace, and the end
    /// flags those a step would have set.
    fn check_installed_state(&self) -> Result<()> {
        for (i, uav) in self.uavs.iter().enumerate() {
            let [x, y, z, _] = uav.configuration;
            let inside = self.fixed.workspace.contains_point(&[x, y, z].into());
            if uav.alive && !inside {
                return Err(Error::Snapshot(format!(
                    "uav_{i} is flying outside the workspace, at [{x}, {y}, {z}]"
                )));
            }
        }
        if (self.terminated, self.truncated) != self.episode_end() {
            return Err(Error::Snapshot(format!(
                "the end flags (terminated {}, truncated {}) do not follow from the state (step \
                 {}, limit {})",
                self.terminated, self.truncated, self.steps, self.scenario.max_steps
            )));
        }
        Ok(())
    }

    /// Every check of [`set_episode_state`](Self::set_episode_state); returns the vehicles with
    /// the snapshot's motion (built from this world's, so that only their motion is restored).
    fn check_episode_state(&self, state: &mut WorldState) -> Result<Vec<Vehicle>> {
        let scenario = &self.scenario;
        let (num_uavs, num_targets) = (scenario.uavs.len(), scenario.targets.len());
        let num_obstacles = scenario.obstacles.len();
        check_len("uavs", state.uavs.len(), num_uavs)?;
        let mut vehicles = Vec::with_capacity(num_uavs);
        for (i, saved) in state.uavs.iter().enumerate() {
            let mut vehicle = self.fixed.vehicles[i].clone();
            vehicle
                .set_motion(&saved.motion)
                .map_err(|e| Error::Snapshot(format!("uav_{i}: {e}")))?;
            if saved.command == CommandKind::ThrustTorque
                && vehicle.mode() == DynamicsMode::Kinematic
            {
                return Err(Error::Snapshot(format!(
                    "uav_{i}: a kinematic UAV cannot take thrust_torque actions"
                )));
            }
            let collision_fits = match saved.collision {
                Some(CollisionWith::Obstacle(o)) => o < num_obstacles,
                Some(CollisionWith::Uav(j)) => j < num_uavs,
                _ => true,
            };
            if !collision_fits {
                return Err(Error::Snapshot(format!(
                    "uav_{i}: its collision names an object that does not exist"
                )));
            }
            // A UAV is disabled exactly when it collides or has spent its distance budget.
            let spent = scenario.budget.distance_spent(saved.distance_flown);
            if saved.alive == (saved.collision.is_some() || spent) {
                return Err(Error::Snapshot(format!(
                    "uav_{i}: alive is {} but its collision is {:?} and its distance budget is {}",
                    saved.alive,
                    saved.collision,
                    if spent { "spent" } else { "not spent" }
                )));
            }
            saved
                .dwell
                .check_restorable(num_targets, self.fixed.compiled.dwell_substeps)
                .map_err(|e| Error::Snapshot(format!("uav_{i}: {e}")))?;
            check_finite(
                &format!("uav_{i} totals"),
                [saved.distance_flown, saved.information_gain],
            )?;
            vehicles.push(vehicle);
        }
        let fixed = &self.fixed;
        check_len(
            "moving obstacles",
            state.moving_poses.len(),
            fixed.moving_ids.len(),
        )?;
        check_len(
            "obstacle motions",
            state.moving_motion.len(),
            fixed.moving_ids.len(),
        )?;
        for (k, pose) in state.moving_poses.iter().enumerate() {
            let numbers = pose
                .translation
                .vector
                .iter()
                .chain(pose.rotation.coords.iter());
            check_finite(&format!("moving obstacle {k} pose"), numbers.copied())?;
            check_unit(
                &format!("moving obstacle {k} rotation"),
                pose.rotation.coords.iter().copied(),
            )?;
            let obstacle = fixed.moving_ids[k];
            let start = fixed.moving_start[k].translation.vector;
            let fresh = ObstacleMotion::new(&scenario.obstacles[obstacle].motion, start);
            state.moving_motion[k].check_restorable(&fresh)?;
            let (low, high) = state.moving_motion[k].reachable_box(
                &start,
                &fixed.moving_half[k],
                &fixed.workspace,
            );
            let centre = pose.translation.vector;
            if let Some(axis) = (0..3).find(|&a| !(low[a]..=high[a]).contains(&centre[a])) {
                return Err(Error::Snapshot(format!(
                    "moving obstacle {k} (obstacles[{obstacle}]) is at {} m on axis {axis}, \
                     outside the {}..{} m its motion can reach",
                    centre[axis], low[axis], high[axis]
                )));
            }
        }
        check_len(
            "target discovery flags",
            state.target_known.len(),
            num_targets,
        )?;
        check_len(
            "obstacle discovery flags",
            state.obstacle_known.len(),
            num_obstacles,
        )?;
        check_len("true classes", state.true_classes.len(), num_targets)?;
        let classes = 1..=scenario.num_classes as i64;
        if let Some(t) = state.true_classes.iter().position(|c| !classes.contains(c)) {
            return Err(Error::Snapshot(format!(
                "target {t}'s true class is outside 1..={}",
                scenario.num_classes
            )));
        }
        state.beliefs.restore_checked(
            num_targets,
            fixed.compiled.sensors.len(),
            scenario.num_classes,
        )?;
        check_len(
            "measured_by",
            state.measured_by.len(),
            num_uavs * num_targets,
        )?;
        // A target is measured only once known, by a UAV that counted the measurement; the
        // world's count is the UAVs' sum.
        let mut total = 0u64;
        for (j, uav) in state.uavs.iter().enumerate() {
            let row = &state.measured_by[j * num_targets..(j + 1) * num_targets];
            if let Some(t) = (0..num_targets).find(|&t| row[t] && !state.target_known[t]) {
                return Err(Error::Snapshot(format!(
                    "uav_{j} has measured target {t}, which is not known"
                )));
            }
            let targets = row.iter().filter(|&&m| m).count() as u64;
            // Without re-measurement a UAV reads each target once; with it, at most one reading
            // per target and sub-step.
            let most = if scenario.allow_remeasurement {
                u128::from(state.steps) * u128::from(fixed.compiled.substeps) * num_targets as u128
            } else {
                u128::from(targets)
            };
            let counted = u64::from(uav.measurements);
            if targets > counted || u128::from(counted) > most {
                return Err(Error::Snapshot(format!(
                    "uav_{j} has measured {targets} targets in {counted} measurements over {} \
                     steps",
                    state.steps
                )));
            }
            total += u64::from(uav.measurements);
        }
        // A target nobody has read still holds its prior (per-UAV knowledge checks the rest
        // against the logs' readings).
        for t in 0..num_targets {
            let read = (0..num_uavs).any(|j| state.measured_by[j * num_targets + t]);
            let prior = fixed.initial_beliefs.belief(t).probabilities();
            if !read && state.beliefs.belief(t).probabilities() != prior {
                return Err(Error::Snapshot(format!(
                    "target {t}'s belief: nobody has read it, but it is not its prior"
                )));
            }
        }
        if total != state.measurements {
            return Err(Error::Snapshot(format!(
                "the world counts {} measurements, its UAVs {total}",
                state.measurements
            )));
        }
        // Steps beyond the limit never happen (the episode is truncated at it); without a limit,
        // the count stays where the episode clock (steps × decision period) is exact.
        let max_steps = match scenario.max_steps {
            0 => 1 << 53,
            limit => limit,
        };
        if state.steps > max_steps {
            return Err(Error::Snapshot(format!(
                "steps is {}, beyond the episode's limit {max_steps}",
                state.steps
            )));
        }
        Ok(vehicles)
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};

    use super::*;
    use crate::policies::{ApfTeam, TeamPolicy};
    use crate::snapshot::{encode, encode_with_tail};

    /// A central world's snapshot state (its tails, the extras and totals, left aside).
    fn decode_state(bytes: &[u8]) -> WorldSnapshot {
        decode_with_tails::<WorldSnapshot, WorldExtras, EpisodeTotals>(Kind::World, bytes)
            .unwrap()
            .0
    }

    /// `snapshot` as a central world's bytes (no redundant readings).
    fn encode_state(snapshot: &WorldSnapshot) -> Vec<u8> {
        encode_with_tail(Kind::World, snapshot, &WorldExtras::default()).unwrap()
    }
    use crate::world::StepOutcome;

    /// What an observer sees of a step: the outcome plus every UAV's rigid-body state, every
    /// target's belief and every obstacle's pose.
    fn observed(world: &World, outcome: StepOutcome) -> (StepOutcome, Vec<String>) {
        let mut seen: Vec<String> = (0..world.num_uavs())
            .map(|j| format!("{:?}", world.uav_state(j).unwrap()))
            .collect();
        seen.extend((0..world.num_targets()).map(|t| format!("{:?}", world.belief(t).unwrap())));
        seen.extend((0..world.num_obstacles()).map(|o| format!("{:?}", world.obstacle_pose(o))));
        (outcome, seen)
    }

    /// Steps `world` until it is done or `steps` have passed, with the APF planners' actions
    /// (they fly to the targets, so the episode has measurements) plus noise from `seed`.
    fn run(
        world: &mut World,
        mut team: ApfTeam,
        seed: u64,
        steps: usize,
    ) -> Vec<(StepOutcome, Vec<String>)> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut actions = vec![[0.0; 4]; world.num_uavs()];
        let mut trace = Vec::new();
        while trace.len() < steps && !world.is_done() {
            team.act(world, &mut actions).unwrap();
            for a in actions.iter_mut().flatten() {
                *a += rng.random_range(-0.2..0.2);
            }
            let outcome = world.step(&actions).unwrap();
            trace.push(observed(world, outcome));
        }
        trace
    }

    fn mid_episode(name: &str) -> World {
        let mut world = World::new(Scenario::builtin(name).unwrap()).unwrap();
        world.reset(11);
        let team = ApfTeam::new(world.num_uavs(), 11);
        run(&mut world, team, 5, 25);
        assert!(!world.is_done());
        world
    }

    #[test]
    fn a_restored_world_continues_bit_identically() {
        for name in ["paper_single", "paper_heterogeneous", "paper_wall"] {
            let mut original = mid_episode(name);
            let bytes = original.snapshot().unwrap();
            let mut copy = World::from_snapshot(&bytes).unwrap();
            // In place, into a world of the same scenario at another point of another episode.
            let mut in_place = World::new(original.scenario().clone()).unwrap();
            in_place.reset(99);
            let team = ApfTeam::new(original.num_uavs(), 4);
            run(&mut in_place, team.clone(), 1, 3);
            in_place.restore(&bytes).unwrap();
            let expected = run(&mut original, team.clone(), 7, 150);
            assert!(expected.len() > 10, "{name}: the episode ended too early");
            // (paper_wall's UAVs spend these steps on the wall's far side: no measurement yet.)
            let mut events = expected.iter().flat_map(|(o, _)| &o.events);
            let measures = events.any(|e| matches!(e, crate::world::Event::Measurement { .. }));
            assert!(
                measures || name == "paper_wall",
                "{name}: no measurement after the snapshot"
            );
            assert_eq!(
                run(&mut copy, team.clone(), 7, 150),
                expected,
                "{name}: from_snapshot"
            );
            assert_eq!(
                run(&mut in_place, team, 7, 150),
                expected,
                "{name}: restore"
            );
        }
    }

    #[test]
    fn the_borrowed_encoding_writes_the_bytes_of_the_owned_state() {
        for name in ["paper_single", "paper_heterogeneous"] {
            let world = mid_episode(name);
            let owned = WorldSnapshot {
                scenario_toml: world.scenario_toml().to_owned(),
                state: world.episode_state(),
            };
            let bytes = encode_with_tails(
                Kind::World,
                &owned,
                &world.episode_extras(),
                world.episode_totals(),
            )
            .unwrap();
            assert_eq!(world.snapshot().unwrap(), bytes, "{name}");
        }
    }

    #[test]
    fn restore_switches_scenario_when_the_snapshot_has_another() {
        let source = mid_episode("paper_heterogeneous");
        let mut target = mid_episode("paper_single");
        target.restore(&source.snapshot().unwrap()).unwrap();
        assert_eq!(target.scenario(), source.scenario());
        let mut source = source;
        let team = ApfTeam::new(source.num_uavs(), 2);
        assert_eq!(
            run(&mut target, team.clone(), 3, 20),
            run(&mut source, team, 3, 20)
        );
    }

    #[test]
    fn a_snapshot_that_does_not_fit_is_refused_and_changes_nothing() {
        let world = mid_episode("paper_single");
        let good: WorldSnapshot = decode_state(&world.snapshot().unwrap());
        type Tamper = (&'static str, fn(&mut WorldState));
        let tamper: [Tamper; 7] = [
            ("uavs", |s| {
                s.uavs.pop();
            }),
            ("true class", |s| s.true_classes[0] = 0),
            ("beliefs", |s| {
                s.beliefs = SharedBeliefs::new(Vec::new(), &[]).unwrap()
            }),
            ("dwell", |s| {
                s.uavs[0].dwell.advance(&[1000], 5, &mut Vec::new());
            }),
            ("measured_by", |s| {
                s.measured_by.push(true);
            }),
            ("moving obstacle", |s| {
                s.moving_poses[0].translation.vector.x = f64::NAN
            }),
            ("obstacle motion", |s| s.moving_motion.reverse()),
        ];
        let mut victim = mid_episode("paper_single");
        victim
            .step(&[[0.3; 4]; 1][..].repeat(victim.num_uavs()))
            .unwrap();
        let before = victim.snapshot().unwrap();
        for (what, change) in tamper {
            let mut state = good.state.clone();
            change(&mut state);
            let bytes = encode(
                Kind::World,
                &WorldSnapshot {
                    scenario_toml: good.scenario_toml.clone(),
                    state,
                },
            )
            .unwrap();
            let err = victim.restore(&bytes).expect_err(what);
            assert!(matches!(err, Error::Snapshot(_)), "{what}: {err}");
            assert!(World::from_snapshot(&bytes).is_err(), "{what}");
            assert_eq!(
                victim.snapshot().unwrap(),
                before,
                "{what}: the world changed"
            );
        }
    }

    /// `tamper` applied to a snapshot of `world`, re-encoded with a correct checksum.
    fn forged(world: &World, tamper: impl FnOnce(&mut WorldState)) -> Vec<u8> {
        let mut snapshot: WorldSnapshot = decode_state(&world.snapshot().unwrap());
        tamper(&mut snapshot.state);
        encode_state(&snapshot)
    }

    #[test]
    fn forged_states_with_a_correct_checksum_are_refused() {
        use parry3d_f64::na::{Quaternion, UnitQuaternion};
        type Forgery = (&'static str, fn(&mut WorldState));
        let forgeries: [Forgery; 12] = [
            ("non-unit quaternion", |s| {
                let q = Quaternion::new(2.0, 0.0, 0.0, 0.0);
                s.uavs[0].motion.state_mut().attitude = UnitQuaternion::new_unchecked(q);
            }),
            ("zero quaternion", |s| {
                let q = Quaternion::new(0.0, 0.0, 0.0, 0.0);
                s.uavs[0].motion.state_mut().attitude = UnitQuaternion::new_unchecked(q);
            }),
            ("runaway speed", |s| {
                s.uavs[0].motion.state_mut().velocity.x = 5e3;
            }),
            ("alive outside the workspace", |s| {
                s.uavs[0].motion.state_mut().position.x = 5e6;
            }),
            ("alive with a collision", |s| {
                s.uavs[0].collision = Some(CollisionWith::Ground)
            }),
            ("disabled without a collision", |s| s.uavs[0].alive = false),
            ("steps = u64::MAX", |s| s.steps = u64::MAX),
            ("terminated flag", |s| s.terminated = !s.terminated),
            ("truncated flag", |s| s.truncated = true),
            ("measured_by all true", |s| s.measured_by.fill(true)),
            ("world measurement count", |s| s.measurements += 1),
            ("moving obstacle rotation", |s| {
                s.moving_poses[0].rotation =
                    UnitQuaternion::new_unchecked(Quaternion::new(0.5, 0.0, 0.0, 0.0));
            }),
        ];
        let world = mid_episode("paper_single");
        let mut victim = world.clone();
        let before = victim.snapshot().unwrap();
        for (what, tamper) in forgeries {
            let bytes = forged(&world, tamper);
            let err = victim.restore(&bytes).expect_err(what);
            assert!(matches!(err, Error::Snapshot(_)), "{what}: {err}");
            assert!(World::from_snapshot(&bytes).is_err(), "{what}");
            assert_eq!(
                victim.snapshot().unwrap(),
                before,
                "{what}: the world changed"
            );
        }
        // Derived state (poses, the moving obstacles' broad phase) too: the next steps are an
        // untouched copy's.
        let mut untouched = world.clone();
        let actions = vec![[0.3, -0.2, 0.1, 0.0]; world.num_uavs()];
        for _ in 0..5 {
            assert_eq!(victim.step(&actions), untouched.step(&actions));
        }
        assert_eq!(victim.snapshot().unwrap(), untouched.snapshot().unwrap());
    }

    #[test]
    fn forged_positions_counters_and_beliefs_out_of_their_range_are_refused() {
        type Forgery = (&'static str, &'static str, fn(&mut WorldState));
        let forgeries: [Forgery; 7] = [
            ("moving obstacle at 1e300 m", "moving obstacle 0", |s| {
                s.moving_poses[0].translation.vector.x = 1e300
            }),
            ("moving obstacle 1 km away", "outside the", |s| {
                s.moving_poses[0].translation.vector.y += 1e3
            }),
            (
                "dwell counter of 2^32 - 1",
                "dwell counter of target",
                |s| {
                    s.uavs[0].dwell = DwellTimer::from_counts(vec![(0, u32::MAX)]);
                },
            ),
            ("bounce speed", "motion does not fit", |s| {
                for motion in &mut s.moving_motion {
                    if let ObstacleMotion::Bounce { velocity } = motion {
                        velocity.x *= 1e6;
                    }
                }
            }),
            (
                "a belief certain of a target nobody read",
                "nobody has read it",
                |s| {
                    let t = (0..s.true_classes.len())
                        .find(|&t| !s.measured_by[t])
                        .unwrap();
                    let k = s.beliefs.belief(t).num_classes();
                    let mut certain = vec![0.0; k];
                    certain[0] = 1.0;
                    *s.beliefs.belief_mut(t) = crate::info::Belief::from_prior(&certain).unwrap();
                    let n = s.beliefs.len();
                    let (_, values) = s.beliefs.caches_mut();
                    values.iter_mut().skip(t).step_by(n).for_each(|v| *v = 0.0);
                },
            ),
            (
                "more measurements than measured targets",
                "measurements over",
                |s| {
                    s.uavs[0].measurements += 1;
                    s.measurements += 1;
                },
            ),
            ("2^32 - 1 measurements", "measurements over", |s| {
                s.measurements += u64::from(u32::MAX - s.uavs[0].measurements);
                s.uavs[0].measurements = u32::MAX;
            }),
        ];
        let world = mid_episode("paper_single");
        assert!(world
            .moving_motion
            .iter()
            .any(|m| matches!(m, ObstacleMotion::Bounce { .. })));
        let mut victim = world.clone();
        let before = victim.snapshot().unwrap();
        for (what, message, tamper) in forgeries {
            let bytes = forged(&world, tamper);
            match victim.restore(&bytes) {
                Err(Error::Snapshot(m)) => assert!(m.contains(message), "{what}: {m}"),
                other => panic!("{what}: {other:?}"),
            }
            assert!(World::from_snapshot(&bytes).is_err(), "{what}");
            assert_eq!(
                victim.snapshot().unwrap(),
                before,
                "{what}: the world changed"
            );
        }
    }

    #[test]
    fn forged_entropy_caches_are_recomputed_and_forged_values_refused() {
        let world = mid_episode("paper_heterogeneous");
        let mut snapshot: WorldSnapshot = decode_state(&world.snapshot().unwrap());
        let (entropies, _) = snapshot.state.beliefs.caches_mut();
        entropies.iter_mut().for_each(|h| *h = 1.7e308);
        let restored = World::from_snapshot(&encode_state(&snapshot)).unwrap();
        assert_eq!(restored.total_entropy(), world.total_entropy());
        // The episode states agree (the forged bytes carry no totals: those restore as zeros).
        let state_bytes = |w: &World| encode_state(&decode_state(&w.snapshot().unwrap()));
        assert_eq!(state_bytes(&restored), state_bytes(&world));
        for forged in [-1e300, 1e300, -1e-6, f64::NAN] {
            let mut snapshot: WorldSnapshot = decode_state(&world.snapshot().unwrap());
            snapshot.state.beliefs.caches_mut().1[1] = forged;
            let bytes = encode_state(&snapshot);
            let err = World::from_snapshot(&bytes).unwrap_err();
            assert!(
                matches!(err, Error::Snapshot(ref m) if m.contains("information value")),
                "{forged}: {err}"
            );
        }
    }

    #[test]
    fn every_truncation_and_many_byte_flips_are_refused() {
        let mut world = mid_episode("paper_heterogeneous");
        let bytes = world.snapshot().unwrap();
        let before = bytes.clone();
        for len in (0..bytes.len()).step_by(7) {
            assert!(matches!(
                world.restore(&bytes[..len]),
                Err(Error::Snapshot(_))
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..300 {
            let mut flipped = bytes.clone();
            let at = rng.random_range(0..flipped.len());
            flipped[at] ^= 1 << rng.random_range(0..8);
            assert!(
                matches!(world.restore(&flipped), Err(Error::Snapshot(_))),
                "byte {at}"
            );
        }
        assert_eq!(world.snapshot().unwrap(), before);
    }
}
