//! One world of a batch and its per-episode bookkeeping.
use super::super::episode_seed::episode_seed;
use crate::observation::{write_agent_observations, ObservationScratch};
use crate::world::{StepOutcome, World};
use crate::Result;

/// One world of the batch with its per-episode bookkeeping.
pub(super) struct Slot {
    pub(super) world: World,
    pub(super) scratch: ObservationScratch,
    /// Episodes started since the last [`BatchWorld::reset`](super::BatchWorld::reset) (0 during the first).
    pub(super) episode: u64,
    /// Episodes started since the batch was built (resets included): tells followers such as
    /// [`BatchTeams`](crate::batch::BatchTeams) that the world has started a new episode even when (seed, episode)
    /// repeats after a reset with the same seed.
    pub(super) started: u64,
    /// Which UAVs are still flying, tracked from the step outcomes' `collided` and
    /// `budget_spent` (the only ways a UAV leaves play) so that stepping needs no per-step
    /// allocation for it.
    pub(super) alive: Vec<bool>,
    /// `NextStep` mode: the episode ended in the previous call; the next call resets the world.
    pub(super) pending_reset: bool,
    /// The last step's outcome (its storage reused from step to step).
    pub(super) outcome: StepOutcome,
}

/// A slot's episode state, kept to put back when a long step is interrupted.
pub(super) struct SlotBackup {
    pub(super) world: World,
    pub(super) episode: u64,
    pub(super) started: u64,
    pub(super) alive: Vec<bool>,
    pub(super) pending_reset: bool,
}

impl SlotBackup {
    pub(super) fn of(slot: &Slot) -> SlotBackup {
        SlotBackup {
            world: slot.world.clone(),
            episode: slot.episode,
            started: slot.started,
            alive: slot.alive.clone(),
            pending_reset: slot.pending_reset,
        }
    }

    pub(super) fn put_back(self, slot: &mut Slot) {
        slot.world = self.world;
        slot.episode = self.episode;
        slot.started = self.started;
        slot.alive = self.alive;
        slot.pending_reset = self.pending_reset;
    }
}

impl Slot {
    pub(super) fn start_episode(&mut self, seed: u64, index: usize) {
        self.world
            .reset_indexed(episode_seed(seed, self.episode), index as u64);
        self.started += 1;
        self.alive.fill(true);
        self.pending_reset = false;
    }

    pub(super) fn observe(&mut self, out: &mut [f32]) -> Result<()> {
        write_agent_observations(&self.world, &mut self.scratch, out)
    }
}
