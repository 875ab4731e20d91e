use crate::interrupt::Poll;
use crate::world::World;
use crate::{Error, Result};

/// A policy that decides for every UAV of one world at once, reset at each episode: what
/// [`BatchTeams`](crate::batch::BatchTeams) runs in every world of a batch.
pub trait TeamPolicy: Send {
    /// What a decision changes in the policy besides caches of the world's fixed geometry: kept
    /// to put back when a decision is interrupted.
    type Progress: Send;

    /// Back to the start of an episode; `seed` seeds whatever the policy samples.
    fn reset(&mut self, seed: u64);

    /// One decision for every UAV of `world`: normalised env actions into `actions` (one row
    /// per UAV; zeros for disabled UAVs), `poll` counting the planning work.
    fn decide(&mut self, world: &World, actions: &mut [[f64; 4]], poll: &mut Poll) -> Result<()>;

    /// The policy's [`Progress`](Self::Progress) now.
    fn progress(&self) -> Self::Progress;

    /// Puts back `progress`, taken before a decision of this episode.
    fn set_progress(&mut self, progress: Self::Progress);

    /// One [`decide`](Self::decide) that is never interrupted.
    fn act(&mut self, world: &World, actions: &mut [[f64; 4]]) -> Result<()> {
        self.decide(world, actions, &mut Poll::never())
    }

    /// [`act`](Self::act), asking `interrupted` every
    /// [`WORK_PER_POLL`](crate::interrupt::WORK_PER_POLL) units of planning work whether to stop.
    /// Stopped, it returns [`Error::Interrupted`] and the policy decides afterwards exactly as if
    /// the call had not been made (what it keeps are caches of the world's fixed geometry).
    fn act_interruptible(
        &mut self,
        world: &World,
        actions: &mut [[f64; 4]],
        interrupted: &mut dyn FnMut() -> bool,
    ) -> Result<()> {
        let before = self.progress();
        let result = self.decide(world, actions, &mut Poll::new(interrupted));
        if matches!(result, Err(Error::Interrupted)) {
            self.set_progress(before);
        }
        result
    }
}

/// The checks every team policy makes on its arguments.
pub(super) fn check_team(world: &World, num_uavs: usize, actions: &[[f64; 4]]) -> Result<()> {
    if world.num_uavs() != num_uavs {
        return Err(Error::param(
            "world",
            format!(
                "has {} UAVs, this team plans for {num_uavs}",
                world.num_uavs()
            ),
        ));
    }
    if actions.len() < num_uavs {
        return Err(Error::param(
            "actions",
            format!("expected {num_uavs} actions, got {}", actions.len()),
        ));
    }
    Ok(())
}
