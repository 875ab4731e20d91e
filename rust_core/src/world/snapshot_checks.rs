//! The checks of a snapshot's episode state against the world it is restored into.
use super::contact::CollisionWith;
use super::motion::ObstacleMotion;
use super::snapshot_state::WorldState;
use super::state::World;
use crate::flight::{CommandKind, DynamicsMode, Vehicle};
use crate::snapshot::{check_finite, check_len, check_unit};
use crate::{Error, Result};

impl World {
    /// Every check of [`set_episode_state`](Self::set_episode_state); returns the vehicles with
    /// the snapshot's motion (built from this world's, so that only their motion is restored).
    pub(super) fn check_episode_state(&self, state: &mut WorldState) -> Result<Vec<Vehicle>> {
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
    use super::*;
    use crate::world::snapshot::WorldSnapshot;
    use crate::world::snapshot_forgery::{
        decode_state, encode_state, forged, mid_episode, refused_unchanged,
    };
    use crate::world::DwellTimer;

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
            match refused_unchanged(&mut victim, &bytes, &before, what) {
                Error::Snapshot(m) => assert!(m.contains(message), "{what}: {m}"),
                other => panic!("{what}: {other:?}"),
            }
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
}
