//! Installing a checked snapshot state: swapped in, checked, swapped back out on failure.
use super::knowledge_snapshot::WorldExtras;
use super::snapshot_state::WorldState;
use super::state::{rebuild_moving_phase, World};
use crate::flight::Vehicle;
use crate::{Error, Result};

impl World {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snapshot::{encode, Kind};
    use crate::world::snapshot::WorldSnapshot;
    use crate::world::snapshot_forgery::{decode_state, forged, mid_episode, refused_unchanged};
    use crate::world::{CollisionWith, SharedBeliefs};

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
            let err = refused_unchanged(&mut victim, &bytes, &before, what);
            assert!(matches!(err, Error::Snapshot(_)), "{what}: {err}");
        }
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
            let err = refused_unchanged(&mut victim, &bytes, &before, what);
            assert!(matches!(err, Error::Snapshot(_)), "{what}: {err}");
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
}
