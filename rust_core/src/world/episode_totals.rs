//! Each UAV's totals over the episode so far, the numbers the env front ends report in their
//! infos (`total_information_gain`, `total_distance`, ...). They are the per-step values of
//! [`StepOutcome`] and of [`step_rewards`] summed step by step from zero at the reset, one f64
//! addition per step and UAV, so that they equal the sums a front end would form from the steps
//! it sees (the UAV's own running `distance_flown` adds sub-step by sub-step and rounds
//! otherwise). They travel in the world's snapshot after its extras; a snapshot written before
//! they were kept restores them as zeros.
use serde::{Deserialize, Serialize};

use super::events::{Event, StepOutcome};
use super::reward::step_rewards;
use super::snapshot_state::WorldState;
use super::{World, WorldExtras};
use crate::snapshot::{check_finite, check_len};
use crate::{Error, Result};

/// Each UAV's totals over the episode so far (index = agent number).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeTotals {
    /// Entropy removed from the shared beliefs by the UAV's own measurements, bits.
    pub information_gain: Vec<f64>,
    /// Path length flown, m.
    pub distance_flown: Vec<f64>,
    /// Thrust impulse ∫ u_f dt, N·s.
    pub thrust_impulse: Vec<f64>,
    /// The step rewards ([`step_rewards`]) summed: the agent's return so far.
    pub episode_return: Vec<f64>,
    /// Steps in which the UAV collided (0 or 1: a collided UAV is disabled).
    pub collisions: Vec<u64>,
    /// Measurements the UAV took.
    pub measurements: Vec<u64>,
}

impl EpisodeTotals {
    /// Zero totals for `num_uavs` UAVs, keeping the vectors' storage.
    pub(crate) fn reset(&mut self, num_uavs: usize) {
        for values in [
            &mut self.information_gain,
            &mut self.distance_flown,
            &mut self.thrust_impulse,
            &mut self.episode_return,
        ] {
            values.clear();
            values.resize(num_uavs, 0.0);
        }
        for counts in [&mut self.collisions, &mut self.measurements] {
            counts.clear();
            counts.resize(num_uavs, 0);
        }
    }

    /// Adds one step: its outcome and its `rewards`.
    fn add(&mut self, outcome: &StepOutcome, rewards: &[f64]) {
        let sums = [
            (&mut self.distance_flown, &outcome.distance_flown),
            (&mut self.thrust_impulse, &outcome.thrust_impulse),
            (&mut self.information_gain, &outcome.information_gain),
        ];
        for (total, step) in sums {
            total.iter_mut().zip(step).for_each(|(t, v)| *t += v);
        }
        for (total, collided) in self.collisions.iter_mut().zip(&outcome.collided) {
            *total += u64::from(*collided);
        }
        for (total, reward) in self.episode_return.iter_mut().zip(rewards) {
            *total += reward;
        }
        for event in &outcome.events {
            if let Event::Measurement { uav, .. } = event {
                self.measurements[*uav] += 1;
            }
        }
    }

    /// Checks totals read from a snapshot against a world of `num_uavs` UAVs.
    fn check(&self, num_uavs: usize) -> Result<()> {
        let lengths = [
            ("information_gain", self.information_gain.len()),
            ("distance_flown", self.distance_flown.len()),
            ("thrust_impulse", self.thrust_impulse.len()),
            ("episode_return", self.episode_return.len()),
            ("collisions", self.collisions.len()),
            ("measurements", self.measurements.len()),
        ];
        for (name, len) in lengths {
            check_len(&format!("episode totals: {name}"), len, num_uavs)?;
        }
        for (name, values) in [
            ("information_gain", &self.information_gain),
            ("distance_flown", &self.distance_flown),
            ("thrust_impulse", &self.thrust_impulse),
            ("episode_return", &self.episode_return),
        ] {
            check_finite(&format!("episode totals: {name}"), values.iter().copied())?;
        }
        if let Some(uav) = self.collisions.iter().position(|&c| c > 1) {
            return Err(Error::Snapshot(format!(
                "episode totals: uav_{uav} collided {} times (a collided UAV is disabled)",
                self.collisions[uav]
            )));
        }
        Ok(())
    }
}

impl World {
    /// Each UAV's totals over the episode so far (zeros after a reset).
    pub fn episode_totals(&self) -> &EpisodeTotals {
        &self.totals
    }

    /// The rewards ([`step_rewards`]) of the last step (zeros after a reset or a restore).
    pub fn last_rewards(&self) -> &[f64] {
        &self.last_rewards
    }

    /// Adds a finished step's outcome to the totals.
    pub(super) fn add_step_totals(&mut self, outcome: &StepOutcome) {
        self.last_rewards.resize(self.uavs.len(), 0.0);
        step_rewards(&self.scenario.reward, outcome, &mut self.last_rewards);
        self.totals.add(outcome, &self.last_rewards);
    }

    /// Zero totals and rewards (at a reset).
    pub(super) fn reset_step_totals(&mut self) {
        let r = self.uavs.len();
        self.totals.reset(r);
        self.last_rewards.clear();
        self.last_rewards.resize(r, 0.0);
    }

    /// [`set_episode_state`](Self::set_episode_state) and the snapshot's totals (zeros for a
    /// snapshot without them), checked first: on error the world is as it was.
    pub(crate) fn set_episode_state_and_totals(
        &mut self,
        state: WorldState,
        extras: Option<WorldExtras>,
        totals: Option<EpisodeTotals>,
    ) -> Result<()> {
        let totals = match totals {
            Some(totals) => {
                totals.check(self.uavs.len())?;
                totals
            }
            None => {
                let mut zero = EpisodeTotals::default();
                zero.reset(self.uavs.len());
                zero
            }
        };
        self.set_episode_state(state, extras)?;
        self.totals = totals;
        self.last_rewards.fill(0.0);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policies::{ApfTeam, TeamPolicy};
    use crate::scenario::Scenario;
    use crate::snapshot::{decode_with_tails, encode_with_tail, Kind};
    use crate::world::{step_rewards, WorldExtras};

    /// A `paper_heterogeneous` world stepped `steps` times with varied actions, and the totals
    /// summed here from the outcomes the steps returned (the reference).
    fn stepped(steps: usize) -> (World, EpisodeTotals) {
        let mut scenario = Scenario::builtin("paper_heterogeneous").unwrap();
        scenario.reward.team_share = 0.5;
        let mut world = World::new(scenario).unwrap();
        world.reset(3);
        let r = world.num_uavs();
        let mut team = ApfTeam::new(r, 1);
        let mut expected = EpisodeTotals::default();
        expected.reset(r);
        for k in 0..steps {
            if world.is_done() {
                break;
            }
            // The APF planner measures; every few steps a varied action instead.
            let mut actions = vec![[0.0; 4]; r];
            team.act(&world, &mut actions).unwrap();
            if k % 5 == 4 {
                actions[0] = [0.1 * (k % 7) as f64 - 0.3, 0.2, 0.1, -0.2];
            }
            let outcome = world.step(&actions).unwrap();
            let mut rewards = vec![0.0; r];
            step_rewards(&world.scenario().reward, &outcome, &mut rewards);
            assert_eq!(world.last_rewards(), rewards.as_slice());
            for (j, reward) in rewards.iter().enumerate() {
                expected.distance_flown[j] += outcome.distance_flown[j];
                expected.thrust_impulse[j] += outcome.thrust_impulse[j];
                expected.information_gain[j] += outcome.information_gain[j];
                expected.episode_return[j] += reward;
                expected.collisions[j] += u64::from(outcome.collided[j]);
            }
            for event in &outcome.events {
                if let Event::Measurement { uav, .. } = event {
                    expected.measurements[*uav] += 1;
                }
            }
        }
        (world, expected)
    }

    #[test]
    fn the_totals_are_the_step_by_step_sums_and_a_reset_zeroes_them() {
        let (mut world, expected) = stepped(150);
        assert_eq!(world.episode_totals(), &expected);
        assert!(
            expected.measurements.iter().sum::<u64>() > 0,
            "the episode measured"
        );
        assert!(expected.distance_flown.iter().all(|&d| d > 0.0));
        world.reset(4);
        let mut zero = EpisodeTotals::default();
        zero.reset(world.num_uavs());
        assert_eq!(world.episode_totals(), &zero);
    }

    #[test]
    fn the_totals_travel_in_the_snapshot_and_an_older_one_restores_them_as_zeros() {
        let (world, expected) = stepped(30);
        let bytes = world.snapshot().unwrap();
        let restored = World::from_snapshot(&bytes).unwrap();
        assert_eq!(restored.episode_totals(), &expected);
        let mut other = stepped(5).0;
        other.restore(&bytes).unwrap();
        assert_eq!(other.episode_totals(), &expected);
        // The same state written without the totals (as before they were kept).
        type Parts = (
            (String, WorldState),
            Option<WorldExtras>,
            Option<EpisodeTotals>,
        );
        let ((toml, state), extras, _): Parts = decode_with_tails(Kind::World, &bytes).unwrap();
        let older = encode_with_tail(Kind::World, &(toml, state), &extras.unwrap()).unwrap();
        let restored = World::from_snapshot(&older).unwrap();
        assert!(restored
            .episode_totals()
            .distance_flown
            .iter()
            .all(|&d| d == 0.0));
        assert_eq!(restored.snapshot().unwrap().len(), bytes.len());
    }

    #[test]
    fn forged_totals_are_refused_and_change_nothing() {
        let (mut world, _) = stepped(10);
        let before = world.snapshot().unwrap();
        type Parts = (
            (String, WorldState),
            Option<WorldExtras>,
            Option<EpisodeTotals>,
        );
        let forge = |edit: &dyn Fn(&mut EpisodeTotals)| {
            let ((toml, state), extras, totals): Parts =
                decode_with_tails(Kind::World, &before).unwrap();
            let mut totals = totals.unwrap();
            edit(&mut totals);
            crate::snapshot::encode_with_tails(
                Kind::World,
                &(toml, state),
                &extras.unwrap(),
                &totals,
            )
            .unwrap()
        };
        type Forgery<'a> = (&'a str, &'a dyn Fn(&mut EpisodeTotals));
        let forgeries: [Forgery<'_>; 3] = [
            ("distance_flown", &|t| t.distance_flown.push(1.0)),
            ("episode_return", &|t| t.episode_return[0] = f64::NAN),
            ("collided 2 times", &|t| t.collisions[0] = 2),
        ];
        for (what, edit) in forgeries {
            let err = world.restore(&forge(edit)).expect_err(what);
            assert!(err.to_string().contains(what), "{what}: {err}");
            assert_eq!(world.snapshot().unwrap(), before, "{what}");
        }
    }
}
