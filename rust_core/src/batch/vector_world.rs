use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::autoreset::AutoresetMode;
use super::buffers::BatchBuffers;
use super::episode_seed::episode_seed;
use super::process_pool::ProcessPool;
use crate::observation::{
    agent_layout, state_layout, write_agent_observations, write_state, ObservationScratch,
};
use crate::scenario::Scenario;
use crate::world::{step_rewards, StepOutcome, World};
use crate::{interrupt, Error, Result};

// Batch snapshots live in their own file but read the batch's private fields.
#[path = "snapshot.rs"]
mod snapshot;

/// One world of the batch with its per-episode bookkeeping.
struct Slot {
    world: World,
    scratch: ObservationScratch,
    /// Episodes started since the last [`BatchWorld::reset`] (0 during the first).
    episode: u64,
    /// Episodes started since the batch was built (resets included): tells followers such as
    /// [`super::BatchApf`] that the world has started a new episode even when (seed, episode)
    /// repeats after a reset with the same seed.
    started: u64,
    /// Which UAVs are still flying, tracked from the step outcomes' `collided` and
    /// `budget_spent` (the only ways a UAV leaves play) so that stepping needs no per-step
    /// allocation for it.
    alive: Vec<bool>,
    /// `NextStep` mode: the episode ended in the previous call; the next call resets the world.
    pending_reset: bool,
    /// The last step's outcome (its storage reused from step to step).
    outcome: StepOutcome,
}

/// A slot's episode state, kept to put back when a long step is interrupted.
struct SlotBackup {
    world: World,
    episode: u64,
    started: u64,
    alive: Vec<bool>,
    pending_reset: bool,
}

impl SlotBackup {
    fn of(slot: &Slot) -> SlotBackup {
        SlotBackup {
            world: slot.world.clone(),
            episode: slot.episode,
            started: slot.started,
            alive: slot.alive.clone(),
            pending_reset: slot.pending_reset,
        }
    }

    fn put_back(self, slot: &mut Slot) {
        slot.world = self.world;
        slot.episode = self.episode;
        slot.started = self.started;
        slot.alive = self.alive;
        slot.pending_reset = self.pending_reset;
    }
}

impl Slot {
    fn start_episode(&mut self, seed: u64, index: usize) {
        self.world
            .reset_indexed(episode_seed(seed, self.episode), index as u64);
        self.started += 1;
        self.alive.fill(true);
        self.pending_reset = false;
    }

    fn observe(&mut self, out: &mut [f32]) -> Result<()> {
        write_agent_observations(&self.world, &mut self.scratch, out)
    }
}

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

/// Most worlds in one batch.
pub const MAX_BATCH_WORLDS: usize = 1 << 16;
/// Most values in one batch's observation (or state) buffer: `num_worlds × agents × size`
/// (1 GiB of float32).
pub const MAX_BATCH_VALUES: usize = 1 << 28;

/// N worlds of one scenario stepped together, in parallel on a pool of its own.
///
/// World `i`'s episode `k` (counted from the last [`reset`](Self::reset), 0-based) is
/// `World::reset_indexed(episode_seed(seed, k), i)`: the results of a world depend on (seed, i,
/// k) and its actions only, whatever the batch size or the number of threads. Auto-reset follows
/// the [`AutoresetMode`]. Rewards are [`step_rewards`]; an agent that did not act (it collided
/// earlier, or its world is being reset) gets reward 0 and `active = false`.
pub struct BatchWorld {
    slots: Vec<Slot>,
    pool: ProcessPool,
    mode: AutoresetMode,
    seed: u64,
    num_agents: usize,
    observation_size: usize,
    state_size: usize,
    /// Agent whose termination also ends its world's episode (single-learner vector envs).
    ends_episode: Option<usize>,
}

impl std::fmt::Debug for BatchWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BatchWorld")
            .field("num_worlds", &self.slots.len())
            .field("num_agents", &self.num_agents)
            .field("mode", &self.mode)
            .field("threads", &self.pool.current_num_threads())
            .finish()
    }
}

impl BatchWorld {
    /// `num_worlds` copies of `scenario` reset with `seed`, stepped by `threads` threads (0: one
    /// per core, or `RAYON_NUM_THREADS`).
    pub fn new(
        scenario: Scenario,
        num_worlds: usize,
        seed: u64,
        mode: AutoresetMode,
        threads: usize,
    ) -> Result<BatchWorld> {
        if num_worlds == 0 {
            return Err(Error::param("num_worlds", "must be at least 1"));
        }
        if num_worlds > MAX_BATCH_WORLDS {
            return Err(Error::param(
                "num_worlds",
                format!("must be at most {MAX_BATCH_WORLDS}, got {num_worlds}"),
            ));
        }
        let observation_size = agent_layout(&scenario).size();
        let state_size = state_layout(&scenario).size();
        let num_agents = scenario.uavs.len();
        let values = num_worlds
            .saturating_mul(num_agents)
            .saturating_mul(observation_size)
            .max(num_worlds.saturating_mul(state_size));
        if values > MAX_BATCH_VALUES {
            return Err(Error::param(
                "num_worlds",
                format!(
                    "{num_worlds} worlds of this scenario need {values} observation values, at \
                     most {MAX_BATCH_VALUES}"
                ),
            ));
        }
        crate::scenario::check_belief_values("num_worlds", &scenario, num_worlds)?;
        let prototype = World::new(scenario)?;
        let pool = ProcessPool::new(threads)?;
        let slots = (0..num_worlds)
            .map(|_| Slot {
                world: prototype.clone(),
                scratch: ObservationScratch::default(),
                episode: 0,
                started: 0,
                alive: vec![true; num_agents],
                pending_reset: false,
                outcome: StepOutcome::default(),
            })
            .collect();
        let mut batch = BatchWorld {
            slots,
            pool,
            mode,
            seed,
            num_agents,
            observation_size,
            state_size,
            ends_episode: None,
        };
        batch.reset_worlds(seed)?;
        Ok(batch)
    }

    fn reset_worlds(&mut self, seed: u64) -> Result<()> {
        let slots = &mut self.slots;
        self.pool.install(|| {
            slots.par_iter_mut().enumerate().for_each(|(i, slot)| {
                slot.episode = 0;
                slot.start_episode(seed, i);
            })
        })?;
        self.seed = seed;
        Ok(())
    }

    /// Starts episode 0 of every world from `seed` and writes the first observations
    /// (`(n, r, size)`) into `observations`.
    pub fn reset(&mut self, seed: u64, observations: &mut [f32]) -> Result<()> {
        self.check_observations("observations", observations)?;
        self.reset_worlds(seed)?;
        self.observe(observations)
    }

    /// Starts every world's next episode (episode `k + 1` of the current seed, as an auto-reset
    /// would; `reset` without a new seed) and writes the first observations.
    pub fn reset_next_episodes(&mut self, observations: &mut [f32]) -> Result<()> {
        self.check_observations("observations", observations)?;
        let seed = self.seed;
        let slots = &mut self.slots;
        self.pool.install(|| {
            slots.par_iter_mut().enumerate().for_each(|(i, slot)| {
                slot.episode += 1;
                slot.start_episode(seed, i);
            })
        })?;
        self.observe(observations)
    }

    /// Writes every agent's current observation (`(n, r, size)`).
    pub fn observe(&mut self, observations: &mut [f32]) -> Result<()> {
        self.check_observations("observations", observations)?;
        let rows = self.num_agents * self.observation_size;
        let slots = &mut self.slots;
        self.pool.install(|| {
            slots
                .par_iter_mut()
                .zip(observations.par_chunks_mut(rows))
                .try_for_each(|(slot, out)| slot.observe(out))
        })?
    }

    /// Writes every world's global state (`(n, state_size)`, layout `state_layout`).
    pub fn write_states(&self, states: &mut [f32]) -> Result<()> {
        let expected = self.slots.len() * self.state_size;
        if states.len() != expected {
            return Err(Error::param(
                "states",
                format!("expected {expected} values, got {}", states.len()),
            ));
        }
        let slots = &self.slots;
        self.pool.install(|| {
            slots
                .par_iter()
                .zip(states.par_chunks_mut(self.state_size))
                .try_for_each(|(slot, out)| write_state(&slot.world, out))
        })?
    }

    fn check_observations(&self, field: &str, out: &[f32]) -> Result<()> {
        let expected = self.slots.len() * self.num_agents * self.observation_size;
        if out.len() != expected {
            return Err(Error::param(
                field,
                format!("expected {expected} values, got {}", out.len()),
            ));
        }
        Ok(())
    }

    /// Errors, naming the world and agent, on the first non-finite action of an agent that will
    /// act (flying, in a world that is neither about to be reset nor over since its reset);
    /// others' actions are ignored.
    pub fn check_actions(&self, actions: &[[f64; 4]]) -> Result<()> {
        let expected = self.slots.len() * self.num_agents;
        if actions.len() != expected {
            return Err(Error::InvalidAction {
                agent: "actions".into(),
                message: format!(
                    "expected {expected} actions ({} worlds × {} agents), got {}",
                    self.slots.len(),
                    self.num_agents,
                    actions.len()
                ),
            });
        }
        // Usually every action is finite: one scan of the contiguous actions, without touching
        // the worlds (which would miss the cache once per world on the calling thread).
        if actions.iter().flatten().all(|v| v.is_finite()) {
            return Ok(());
        }
        for (i, (slot, row)) in self
            .slots
            .iter()
            .zip(actions.chunks_exact(self.num_agents))
            .enumerate()
        {
            if slot.pending_reset || slot.world.is_done() {
                continue;
            }
            for (j, action) in row.iter().enumerate() {
                if !slot.alive[j] {
                    continue;
                }
                if let Some(k) = action.iter().position(|v| !v.is_finite()) {
                    return Err(Error::InvalidAction {
                        agent: format!("world {i}, uav_{j}"),
                        message: format!("action[{k}] is {}", non_finite_name(action[k])),
                    });
                }
            }
        }
        Ok(())
    }

    /// One decision step of every world: `actions` holds `(n, r)` normalised actions,
    /// world-major. Validates the actions and buffers first (nothing changes on error), then
    /// steps the worlds in parallel and writes `out`.
    pub fn step(&mut self, actions: &[[f64; 4]], out: BatchBuffers<'_>) -> Result<()> {
        self.step_interruptible(actions, out, &mut interrupt::never)
    }

    /// [`step`](Self::step), for a step long enough to take a noticeable time (more than
    /// [`WORK_PER_POLL`](interrupt::WORK_PER_POLL) UAV sub-steps in all) run on the pool while
    /// the calling thread asks `interrupted` every [`POLL_INTERVAL`](super::POLL_INTERVAL)
    /// whether to stop. Stopped, it returns [`Error::Interrupted`] with every world and its
    /// bookkeeping as before the call (the output buffers may hold part of the step).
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
        if substeps.saturating_mul(n * r) <= interrupt::WORK_PER_POLL {
            return self.step_worlds(actions, out, None);
        }
        let before: Vec<SlotBackup> = self.slots.iter().map(SlotBackup::of).collect();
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

    /// Makes agent `agent`'s termination (its collision) end its world's episode too, as in a
    /// single-learner env where the episode is the learner's life (`None`: only the world's own
    /// termination or truncation ends it, the default).
    pub fn set_episode_ends_with(&mut self, agent: Option<usize>) -> Result<()> {
        if let Some(j) = agent.filter(|&j| j >= self.num_agents) {
            return Err(Error::param(
                "agent",
                format!("index {j} is outside 0..{}", self.num_agents),
            ));
        }
        self.ends_episode = agent;
        Ok(())
    }

    /// Number of worlds N.
    pub fn num_worlds(&self) -> usize {
        self.slots.len()
    }

    /// Number of agents (UAVs) r per world.
    pub fn num_agents(&self) -> usize {
        self.num_agents
    }

    /// Length of one agent's observation (`agent_layout(scenario).size()`).
    pub fn observation_size(&self) -> usize {
        self.observation_size
    }

    /// Length of one world's global state (`state_layout(scenario).size()`).
    pub fn state_size(&self) -> usize {
        self.state_size
    }

    /// The auto-reset mode.
    pub fn mode(&self) -> AutoresetMode {
        self.mode
    }

    /// The seed of the last reset.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Threads of the batch's pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// World `index` (its episode state, for metrics and rendering).
    pub fn world(&self, index: usize) -> Result<&World> {
        self.slots.get(index).map(|s| &s.world).ok_or_else(|| {
            Error::param(
                "index",
                format!("world {index} is outside 0..{}", self.slots.len()),
            )
        })
    }

    /// The index (0-based, since the last reset) of the episode world `index` is playing.
    pub fn episode(&self, index: usize) -> Result<u64> {
        self.world(index)?;
        Ok(self.slots[index].episode)
    }

    /// How many episodes world `index` has started since the batch was built (resets
    /// included); it changes exactly when the world starts an episode.
    pub fn episodes_started(&self, index: usize) -> Result<u64> {
        self.world(index)?;
        Ok(self.slots[index].started)
    }

    /// Runs `op` on the batch's thread pool (so followers of the batch, like [`super::BatchApf`],
    /// use the same threads instead of rayon's global pool).
    pub(super) fn install<R: Send>(&self, op: impl FnOnce() -> R + Send) -> Result<R> {
        self.pool.install(op)
    }

    /// [`install`](Self::install) while the calling thread polls `interrupted`, setting `stop`
    /// when it says so (see [`ProcessPool::install_interruptible`]).
    pub(super) fn install_interruptible<R: Send>(
        &self,
        op: impl FnOnce() -> R + Send,
        interrupted: &mut dyn FnMut() -> bool,
        stop: &AtomicBool,
    ) -> Result<R> {
        self.pool.install_interruptible(op, interrupted, stop)
    }

    /// Whether each UAV of world `index` is still flying.
    pub fn alive(&self, index: usize) -> Result<&[bool]> {
        self.world(index)?;
        Ok(&self.slots[index].alive)
    }
}

/// Python's spelling of a non-finite float (`nan`, `inf`, `-inf`), as users write it.
fn non_finite_name(value: f64) -> &'static str {
    if value.is_nan() {
        "nan"
    } else if value > 0.0 {
        "inf"
    } else {
        "-inf"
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
