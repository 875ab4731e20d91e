//! One decision step of every world of a batch: the worlds stepped in parallel, episodes ended
//! and auto-reset by the batch's rules, a long step interruptible.
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::super::autoreset::AutoresetMode;
use super::super::buffers::BatchBuffers;
use super::slot::{Slot, SlotBackup};
use super::BatchWorld;
use crate::world::step_rewards;
use crate::{interrupt, Error, Result};

/// UAV sub-steps in a batch step above which the step is interruptible. An interruptible step
/// first copies every world (to put them back when stopped), about a sixth of a 1,024-world
/// full-dynamics step; this many sub-steps are a few tenths of a second of work on two cores, so
/// a Ctrl-C still lands promptly while the batches of the speed tables (up to 4,096 four-UAV
/// worlds at 200 Hz) never pay the copy.
pub const STEP_WORK_BEFORE_POLLING: usize = 1 << 19;

/// One world's share of a step, as the parallel iterator hands it out: the slot, its actions,
/// and its rows of observations, final observations, rewards, terminated, active, truncated,
/// episode_over and reset.
type WorldTask<'a> = (
    &'a mut Slot,
    &'a [[f64; 4]],
    &'a mut [f32],
    &'a mut [f32],
    &'a mut [f64],
    &'a mut [bool],
    &'a mut [bool],
    &'a mut bool,
    &'a mut bool,
    &'a mut bool,
);

/// The per-world views of a [`BatchBuffers`] (one world's rows).
struct WorldRows<'a> {
    observations: &'a mut [f32],
    final_observations: &'a mut [f32],
    rewards: &'a mut [f64],
    terminated: &'a mut [bool],
    active: &'a mut [bool],
    truncated: &'a mut bool,
    episode_over: &'a mut bool,
    reset: &'a mut bool,
}

impl BatchWorld {
    /// One decision step of every world: `actions` holds `(n, r)` normalised actions,
    /// world-major. Validates the actions and buffers first (nothing changes on error), then
    /// steps the worlds in parallel and writes `out`.
    ///
    /// Each world steps exactly as it would alone, and its rewards are [`step_rewards`] of
    /// that step:
    ///
    /// ```
    /// use rust_core::batch::{AutoresetMode, BatchOutputs, BatchWorld};
    /// use rust_core::scenario::Scenario;
    /// use rust_core::world::step_rewards;
    ///
    /// let scenario = Scenario::builtin("paper_heterogeneous")?;
    /// let mut batch = BatchWorld::new(scenario, 2, 7, AutoresetMode::NextStep, 1)?;
    /// let mut out = BatchOutputs::for_batch(&batch);
    /// batch.reset(7, &mut out.observations)?;
    /// let mut alone = batch.world(1)?.clone();
    /// let r = batch.num_agents();
    /// // World-major: world 0's two UAVs, then world 1's.
    /// let actions = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.5, 0.5, 0.0, 0.2]];
    /// batch.step(&actions, out.buffers())?;
    /// let outcome = alone.step(&actions[r..])?;
    /// for uav in 0..r {
    ///     assert_eq!(batch.world(1)?.uav_state(uav)?, alone.uav_state(uav)?);
    /// }
    /// let mut expected = vec![0.0; r];
    /// step_rewards(&alone.scenario().reward, &outcome, &mut expected);
    /// assert_eq!(&out.rewards[r..], &expected[..]);
    /// assert!(out.active.iter().all(|&a| a) && !out.episode_over.contains(&true));
    /// assert_eq!((batch.world(0)?.steps(), batch.world(1)?.steps()), (1, 1));
    /// # Ok::<(), rust_core::Error>(())
    /// ```
    pub fn step(&mut self, actions: &[[f64; 4]], out: BatchBuffers<'_>) -> Result<()> {
        self.step_interruptible(actions, out, &mut interrupt::never)
    }

    /// [`step`](Self::step), for a step long enough to take a noticeable time (more than
    /// [`STEP_WORK_BEFORE_POLLING`] UAV sub-steps in all) run on the pool while the calling
    /// thread asks `interrupted` every [`POLL_INTERVAL`](crate::batch::POLL_INTERVAL) whether to
    /// stop. Stopped, it returns [`Error::Interrupted`] with every world and its bookkeeping as
    /// before the call (the output buffers may hold part of the step).
    pub fn step_interruptible(
        &mut self,
        actions: &[[f64; 4]],
        out: BatchBuffers<'_>,
        interrupted: &mut dyn FnMut() -> bool,
    ) -> Result<()> {
        let (n, r, size) = (self.slots.len(), self.num_agents, self.observation_size);
        out.check(n, r, size)?;
        self.check_actions(actions)?;
        let substeps = self.slots[0].world.substeps_per_step() as usize;
        if substeps.saturating_mul(n * r) <= STEP_WORK_BEFORE_POLLING {
            return self.step_worlds(actions, out, None);
        }
        let slots = &self.slots;
        let before: Vec<SlotBackup> = self
            .pool
            .install(|| slots.par_iter().map(SlotBackup::of).collect())?;
        let result = self.step_worlds(actions, out, Some(interrupted));
        if result == Err(Error::Interrupted) {
            for (slot, saved) in self.slots.iter_mut().zip(before) {
                saved.put_back(slot);
            }
        }
        result
    }

    /// Steps every world (inputs checked): a single world on the calling thread, several on the
    /// pool; with `interrupted`, always on the pool while the calling thread polls it, each world
    /// polling the flag it sets.
    fn step_worlds(
        &mut self,
        actions: &[[f64; 4]],
        out: BatchBuffers<'_>,
        interrupted: Option<&mut dyn FnMut() -> bool>,
    ) -> Result<()> {
        let (n, r, size) = (self.slots.len(), self.num_agents, self.observation_size);
        let rules = EpisodeRules {
            seed: self.seed,
            mode: self.mode,
            ends_episode: self.ends_episode,
        };
        let stop = AtomicBool::new(false);
        let slots = &mut self.slots;
        let BatchBuffers {
            observations,
            final_observations,
            rewards,
            terminated,
            active,
            truncated,
            episode_over,
            reset,
        } = out;
        let work = |(i, (slot, actions, o, f, rw, t, a, tr, e, rs)): (usize, WorldTask<'_>)| {
            let rows = WorldRows {
                observations: o,
                final_observations: f,
                rewards: rw,
                terminated: t,
                active: a,
                truncated: tr,
                episode_over: e,
                reset: rs,
            };
            let mut stopped = || stop.load(Ordering::Relaxed);
            step_world(slot, i, &rules, actions, rows, &mut stopped).map_err(|e| in_world(i, e))
        };
        if n == 1 && interrupted.is_none() {
            // A single world runs on the calling thread: waking the pool would cost more than
            // the step (the results are the same on any thread).
            return work((
                0,
                (
                    &mut slots[0],
                    actions,
                    observations,
                    final_observations,
                    rewards,
                    terminated,
                    active,
                    &mut truncated[0],
                    &mut episode_over[0],
                    &mut reset[0],
                ),
            ));
        }
        let step_all = || {
            (
                slots.par_iter_mut(),
                actions.par_chunks(r),
                observations.par_chunks_mut(r * size),
                final_observations.par_chunks_mut(r * size),
                rewards.par_chunks_mut(r),
                terminated.par_chunks_mut(r),
                active.par_chunks_mut(r),
                truncated.par_iter_mut(),
                episode_over.par_iter_mut(),
                reset.par_iter_mut(),
            )
                .into_par_iter()
                .enumerate()
                .try_for_each(work)
        };
        let Some(interrupted) = interrupted else {
            return self.pool.install(step_all)?;
        };
        let result = self
            .pool
            .install_interruptible(step_all, interrupted, &stop)?;
        if stop.load(Ordering::Relaxed) {
            return Err(Error::Interrupted);
        }
        result
    }
}

/// Prefixes an engine error with the world it came from.
fn in_world(index: usize, err: Error) -> Error {
    match err {
        Error::InvalidAction { agent, message } => Error::InvalidAction {
            agent: format!("world {index}, {agent}"),
            message,
        },
        Error::InvalidState(message) => Error::InvalidState(format!("world {index}: {message}")),
        other => other,
    }
}

/// What decides a world's episodes (copied into every parallel task).
struct EpisodeRules {
    seed: u64,
    mode: AutoresetMode,
    ends_episode: Option<usize>,
}

fn step_world(
    slot: &mut Slot,
    index: usize,
    rules: &EpisodeRules,
    actions: &[[f64; 4]],
    out: WorldRows<'_>,
    interrupted: &mut dyn FnMut() -> bool,
) -> Result<()> {
    let seed = rules.seed;
    if slot.pending_reset {
        slot.episode += 1;
        slot.start_episode(seed, index);
        out.rewards.fill(0.0);
        out.terminated.fill(false);
        out.active.fill(false);
        *out.truncated = false;
        *out.episode_over = false;
        *out.reset = true;
        return slot.observe(out.observations);
    }
    let over = if slot.world.is_done() {
        // Over since its reset (nothing to learn, e.g. every sensor uninformative): this step
        // ends the episode, reward 0, without moving the world.
        out.rewards.fill(0.0);
        out.active.copy_from_slice(&slot.alive);
        out.terminated.fill(slot.world.terminated());
        *out.truncated = slot.world.truncated();
        true
    } else {
        slot.world
            .step_into_interruptible(actions, &mut slot.outcome, interrupted)?;
        let outcome = &slot.outcome;
        step_rewards(&slot.world.scenario().reward, outcome, out.rewards);
        for j in 0..slot.alive.len() {
            out.active[j] = slot.alive[j];
            if !slot.alive[j] {
                out.rewards[j] = 0.0;
            }
            slot.alive[j] &= !(outcome.collided[j] || outcome.budget_spent[j]);
            out.terminated[j] = !slot.alive[j] || outcome.terminated;
        }
        *out.truncated = outcome.truncated;
        let focus_out = rules.ends_episode.is_some_and(|j| !slot.alive[j]);
        outcome.terminated || outcome.truncated || focus_out
    };
    *out.episode_over = over;
    *out.reset = false;
    if !over {
        return slot.observe(out.observations);
    }
    match rules.mode {
        AutoresetMode::NextStep => {
            slot.pending_reset = true;
            slot.observe(out.observations)
        }
        AutoresetMode::SameStep => {
            slot.observe(out.final_observations)?;
            slot.episode += 1;
            slot.start_episode(seed, index);
            *out.reset = true;
            slot.observe(out.observations)
        }
    }
}
