//! The batch of worlds: built, reset, observed and read; its step, action check, slots and
//! snapshots are in the files next to it.
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use super::autoreset::AutoresetMode;
use super::process_pool::ProcessPool;
use crate::observation::{agent_layout, state_layout, write_state, ObservationScratch};
use crate::scenario::Scenario;
use crate::world::{StepOutcome, World};
use crate::{Error, Result};

// The batch's parts live in their own files but read its private fields.
#[path = "action_check.rs"]
mod action_check;
#[path = "batch_step.rs"]
mod batch_step;
#[path = "slot.rs"]
mod slot;
#[path = "snapshot.rs"]
mod snapshot;

pub use batch_step::STEP_WORK_BEFORE_POLLING;
use slot::Slot;

/// Most worlds in one batch.
pub const MAX_BATCH_WORLDS: usize = 1 << 16;
/// Most values in one batch's observation (or state) buffer: `num_envs × agents × size`
/// (1 GiB of float32).
pub const MAX_BATCH_VALUES: usize = 1 << 28;

/// N worlds of one scenario stepped together, in parallel on a pool of its own.
///
/// World `i`'s episode `k` (counted from the last [`reset`](Self::reset), 0-based) is
/// `World::reset_indexed(episode_seed(seed, k), i)`: the results of a world depend on (seed, i,
/// k) and its actions only, whatever the batch size or the number of threads. Auto-reset follows
/// the [`AutoresetMode`]. Rewards are [`step_rewards`](crate::world::step_rewards); an agent that did not act (it collided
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
            .field("num_envs", &self.slots.len())
            .field("num_agents", &self.num_agents)
            .field("mode", &self.mode)
            .field("threads", &self.pool.current_num_threads())
            .finish()
    }
}

impl BatchWorld {
    /// `num_envs` copies of `scenario` reset with `seed`, stepped by `threads` threads (0: one
    /// per core, or `RAYON_NUM_THREADS`).
    pub fn new(
        scenario: Scenario,
        num_envs: usize,
        seed: u64,
        mode: AutoresetMode,
        threads: usize,
    ) -> Result<BatchWorld> {
        if num_envs == 0 {
            return Err(Error::param("num_envs", "must be at least 1"));
        }
        if num_envs > MAX_BATCH_WORLDS {
            return Err(Error::param(
                "num_envs",
                format!("must be at most {MAX_BATCH_WORLDS}, got {num_envs}"),
            ));
        }
        let observation_size = agent_layout(&scenario).size();
        let state_size = state_layout(&scenario).size();
        let num_agents = scenario.uavs.len();
        let values = num_envs
            .saturating_mul(num_agents)
            .saturating_mul(observation_size)
            .max(num_envs.saturating_mul(state_size));
        if values > MAX_BATCH_VALUES {
            return Err(Error::param(
                "num_envs",
                format!(
                    "{num_envs} worlds of this scenario need {values} observation values, at \
                     most {MAX_BATCH_VALUES}"
                ),
            ));
        }
        crate::scenario::check_belief_values("num_envs", &scenario, num_envs)?;
        let prototype = World::new(scenario)?;
        let pool = ProcessPool::new(threads)?;
        let slots = (0..num_envs)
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
    pub fn num_envs(&self) -> usize {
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

    /// Runs `op` on the batch's thread pool (so followers of the batch, like [`BatchTeams`](super::BatchTeams),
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
