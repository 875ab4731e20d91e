//! Batch snapshots: every world's episode state plus the batch's episode bookkeeping (episode
//! counters, live agents, pending auto-resets, seed, auto-reset mode), with the scenario stored
//! once, in the versioned format of [`crate::snapshot`]. The thread count is not state: it is
//! chosen by whoever restores.
use serde::{Deserialize, Serialize};

use super::BatchWorld;
use crate::batch::AutoresetMode;
use crate::snapshot::{check_len, decode_with_tails, encode_with_tails, Kind};
use crate::world::{snapshot_scenario, EpisodeTotals, WorldExtras, WorldState, WorldStateRef};
use crate::{Error, Result};

/// One world of the batch.
#[derive(Serialize, Deserialize)]
struct SlotState {
    world: WorldState,
    episode: u64,
    started: u64,
    alive: Vec<bool>,
    pending_reset: bool,
}

/// What [`BatchWorld::snapshot`] writes (`W`: the world's state, borrowed when writing).
#[derive(Serialize, Deserialize)]
struct BatchSnapshot<S = String, W = SlotState> {
    scenario_toml: S,
    seed: u64,
    mode: AutoresetMode,
    ends_episode: Option<usize>,
    slots: Vec<W>,
}

/// A batch's snapshot as read: the state, then its two tails (each world's extras and episode
/// totals).
type BatchSnapshotRead = (
    BatchSnapshot,
    Option<Vec<WorldExtras>>,
    Option<Vec<EpisodeTotals>>,
);

/// [`SlotState`] borrowed for writing (the same bytes, no copy of the beliefs).
#[derive(Serialize)]
struct SlotStateRef<'a> {
    world: WorldStateRef<'a>,
    episode: u64,
    started: u64,
    alive: &'a [bool],
    pending_reset: bool,
}

impl BatchWorld {
    /// Every world's complete state and the batch's bookkeeping as versioned bytes: a batch
    /// restored from them continues bit-identically under the same actions.
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        let first = &self.slots[0].world;
        let snapshot = BatchSnapshot {
            scenario_toml: first.scenario_toml(),
            seed: self.seed,
            mode: self.mode,
            ends_episode: self.ends_episode,
            slots: self
                .slots
                .iter()
                .map(|slot| SlotStateRef {
                    world: slot.world.episode_state_ref(),
                    episode: slot.episode,
                    started: slot.started,
                    alive: &slot.alive,
                    pending_reset: slot.pending_reset,
                })
                .collect(),
        };
        let extras: Vec<_> = self
            .slots
            .iter()
            .map(|slot| slot.world.episode_extras_ref())
            .collect();
        let totals: Vec<&EpisodeTotals> = self
            .slots
            .iter()
            .map(|slot| slot.world.episode_totals())
            .collect();
        encode_with_tails(Kind::BatchWorld, &snapshot, &extras, &totals)
    }

    /// A batch in the state of `bytes` (from [`snapshot`](Self::snapshot)), stepped by
    /// `threads` threads (0: one per core). Errors: [`Error::Snapshot`].
    pub fn from_snapshot(bytes: &[u8], threads: usize) -> Result<BatchWorld> {
        let (snapshot, extras, totals): BatchSnapshotRead =
            decode_with_tails(Kind::BatchWorld, bytes)?;
        if snapshot.slots.is_empty() {
            return Err(Error::Snapshot("a batch snapshot without worlds".into()));
        }
        let scenario = snapshot_scenario(&snapshot.scenario_toml)?;
        let mut batch = BatchWorld::new(
            scenario,
            snapshot.slots.len(),
            snapshot.seed,
            snapshot.mode,
            threads,
        )?;
        batch.set_state(snapshot, extras, totals)?;
        Ok(batch)
    }

    /// Puts this batch in the state of `bytes`. With the same scenario and number of worlds only
    /// the episode states are replaced; otherwise the batch is rebuilt (same thread count).
    /// Errors as [`from_snapshot`](Self::from_snapshot), and then the batch is left as it was.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let (snapshot, extras, totals): BatchSnapshotRead =
            decode_with_tails(Kind::BatchWorld, bytes)?;
        let same_scenario = snapshot.scenario_toml == self.slots[0].world.scenario_toml();
        if same_scenario && snapshot.slots.len() == self.slots.len() {
            self.set_state(snapshot, extras, totals)
        } else {
            *self = BatchWorld::from_snapshot(bytes, self.threads())?;
            Ok(())
        }
    }

    /// Checks `snapshot` against this batch (same scenario, same number of worlds), then
    /// installs it; on error nothing changed.
    fn set_state(
        &mut self,
        snapshot: BatchSnapshot,
        extras: Option<Vec<WorldExtras>>,
        totals: Option<Vec<EpisodeTotals>>,
    ) -> Result<()> {
        check_len("worlds", snapshot.slots.len(), self.slots.len())?;
        let mut totals = match totals {
            Some(totals) => {
                check_len("worlds' episode totals", totals.len(), self.slots.len())?;
                totals.into_iter().map(Some).collect()
            }
            None => vec![None; self.slots.len()],
        }
        .into_iter();
        let mut extras = match extras {
            Some(extras) => {
                check_len("worlds' extra state", extras.len(), self.slots.len())?;
                extras.into_iter().map(Some).collect()
            }
            None => vec![None; self.slots.len()],
        }
        .into_iter();
        let agents = self.num_agents;
        if snapshot.ends_episode.is_some_and(|j| j >= agents) {
            return Err(Error::Snapshot(format!(
                "episode_ends_with names an agent outside 0..{agents}"
            )));
        }
        // Every world is checked (into a copy) before any slot changes.
        let mut restored = Vec::with_capacity(self.slots.len());
        for (i, (slot, saved)) in self.slots.iter().zip(snapshot.slots).enumerate() {
            check_len(
                &format!("world {i}: live agents"),
                saved.alive.len(),
                agents,
            )?;
            let mut world = slot.world.clone();
            world
                .set_episode_state_and_totals(
                    saved.world,
                    extras.next().flatten(),
                    totals.next().flatten(),
                )
                .map_err(|e| Error::Snapshot(format!("world {i}: {e}")))?;
            // The batch's masks follow from the world: its live agents are the world's, and a
            // world waits for its reset exactly when its episode is over (next_step mode; a
            // same_step world is reset in the step that ends it). A world over since its reset
            // (no step taken) waits for its ending step, or in next_step mode for its reset.
            if saved.alive != world.alive() {
                return Err(Error::Snapshot(format!(
                    "world {i}: the batch's live agents differ from the world's"
                )));
            }
            let over = world.is_done()
                || snapshot
                    .ends_episode
                    .is_some_and(|j| !saved.alive.get(j).copied().unwrap_or(true));
            let next_step = snapshot.mode == AutoresetMode::NextStep;
            let consistent = if world.is_done() && world.steps() == 0 {
                next_step || !saved.pending_reset
            } else {
                saved.pending_reset == (over && next_step) && (next_step || !over)
            };
            if !consistent {
                return Err(Error::Snapshot(format!(
                    "world {i}: episode over {over}, pending reset {} (in {} mode)",
                    saved.pending_reset,
                    snapshot.mode.name()
                )));
            }
            restored.push((
                world,
                saved.episode,
                saved.started,
                saved.alive,
                saved.pending_reset,
            ));
        }
        for (slot, (world, episode, started, alive, pending_reset)) in
            self.slots.iter_mut().zip(restored)
        {
            slot.world = world;
            slot.episode = episode;
            slot.started = started;
            slot.alive = alive;
            slot.pending_reset = pending_reset;
        }
        self.seed = snapshot.seed;
        self.mode = snapshot.mode;
        self.ends_episode = snapshot.ends_episode;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::BatchOutputs;
    use crate::scenario::Scenario;

    /// A batch of 3 `paper_single` worlds stepped `steps` times (episodes of 2 steps).
    fn stepped(steps: usize) -> BatchWorld {
        let mut scenario = Scenario::builtin("paper_single").unwrap();
        scenario.max_steps = 2;
        let mut batch = BatchWorld::new(scenario, 3, 1, AutoresetMode::NextStep, 1).unwrap();
        let mut buffers = BatchOutputs::for_batch(&batch);
        for _ in 0..steps {
            let actions = vec![[0.1; 4]; 3 * batch.num_agents()];
            batch.step(&actions, buffers.buffers()).unwrap();
        }
        batch
    }

    fn forged(batch: &BatchWorld, tamper: impl FnOnce(&mut BatchSnapshot)) -> Vec<u8> {
        let (mut snapshot, extras, totals): BatchSnapshotRead =
            decode_with_tails(Kind::BatchWorld, &batch.snapshot().unwrap()).unwrap();
        tamper(&mut snapshot);
        encode_with_tails(
            Kind::BatchWorld,
            &snapshot,
            &extras.unwrap(),
            &totals.unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn forged_batch_masks_are_refused_and_change_nothing() {
        type Forgery = (&'static str, usize, fn(&mut BatchSnapshot));
        let forgeries: [Forgery; 4] = [
            ("over without a pending reset", 2, |s| {
                s.slots[0].pending_reset = false
            }),
            ("a pending reset while playing", 1, |s| {
                s.slots[1].pending_reset = true
            }),
            ("live mask", 1, |s| s.slots[2].alive[0] = false),
            ("same_step world over", 2, |s| {
                s.mode = AutoresetMode::SameStep;
                s.slots
                    .iter_mut()
                    .for_each(|slot| slot.pending_reset = false);
            }),
        ];
        for (what, steps, tamper) in forgeries {
            let source = stepped(steps);
            let bytes = forged(&source, tamper);
            let mut victim = stepped(1);
            let before = victim.snapshot().unwrap();
            let err = victim.restore(&bytes).expect_err(what);
            assert!(matches!(err, Error::Snapshot(_)), "{what}: {err}");
            assert!(BatchWorld::from_snapshot(&bytes, 1).is_err(), "{what}");
            assert_eq!(
                victim.snapshot().unwrap(),
                before,
                "{what}: the batch changed"
            );
        }
        // The untampered snapshots restore.
        stepped(1).restore(&stepped(2).snapshot().unwrap()).unwrap();
    }

    /// A batch of `worlds` kinematic `paper_single` worlds whose decision lasts `substeps`
    /// physics sub-steps, its hook saying stop when first asked: interrupted (`true`), every
    /// world is as it was; `false` when the step ended before the hook was asked.
    fn interrupted_step_changes_nothing(worlds: usize, substeps: u32) -> bool {
        let mut scenario = Scenario::builtin("paper_single").unwrap();
        scenario.physics_dt = 0.002;
        scenario.decision_period = 0.002 * f64::from(substeps);
        scenario.max_steps = 0;
        for uav in &mut scenario.uavs {
            uav.dynamics = crate::flight::DynamicsMode::Kinematic;
            uav.command = crate::flight::CommandKind::Velocity;
        }
        let mut batch = BatchWorld::new(scenario, worlds, 1, AutoresetMode::NextStep, 1).unwrap();
        let before = batch.snapshot().unwrap();
        let mut buffers = BatchOutputs::for_batch(&batch);
        let actions = vec![[0.01, 0.01, 0.0, 0.0]; worlds * batch.num_agents()];
        let mut polls = 0;
        let result = batch.step_interruptible(&actions, buffers.buffers(), &mut || {
            polls += 1;
            true
        });
        if result.is_ok() && polls == 0 {
            return false;
        }
        assert_eq!(
            result,
            Err(Error::Interrupted),
            "{worlds} worlds x {substeps}"
        );
        assert_eq!(polls, 1);
        assert_eq!(
            batch.snapshot().unwrap(),
            before,
            "{worlds} worlds x {substeps}"
        );
        true
    }

    #[test]
    fn an_interrupted_long_step_leaves_every_world_as_it_was() {
        // Worlds long enough to poll themselves (10^6 sub-steps each): they stop at their next
        // poll once the hook has said so (one poll interval in), far from their end.
        assert!(interrupted_step_changes_nothing(4, 1_000_000));
        // Worlds too short to poll (16,000 sub-steps, under one poll's work), run to their end
        // and put back by the batch: the step must outlast one poll interval for the hook to be
        // asked, so the batch doubles until it does (dozens of worlds in debug builds, hundreds
        // in release ones), instead of always paying for the largest.
        let mut worlds = 16;
        while !interrupted_step_changes_nothing(worlds, 16_000) {
            worlds *= 2;
            assert!(
                worlds <= 4096,
                "{worlds} worlds stepped within one poll interval"
            );
        }
    }
}
