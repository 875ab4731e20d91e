use crate::world::World;
use crate::{Error, Result};

/// A policy that decides for every UAV of one world at once, reset at each episode: what
/// [`BatchTeams`](crate::batch::BatchTeams) runs in every world of a batch.
pub trait TeamPolicy: Send {
    /// Back to the start of an episode; `seed` seeds whatever the policy samples.
    fn reset(&mut self, seed: u64);

    /// One decision for every UAV of `world`: normalised env actions into `actions` (one row
    /// per UAV; zeros for disabled UAVs).
    fn act(&mut self, world: &World, actions: &mut [[f64; 4]]) -> Result<()>;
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
