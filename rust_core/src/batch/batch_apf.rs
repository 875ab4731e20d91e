use rayon::prelude::*;

use super::episode_seed::episode_seed;
use super::vector_world::BatchWorld;
use crate::policies::ApfTeam;
use crate::{Error, Result};

/// The seed of the APF planners of world `index` in an episode whose world seed is `world_seed`
/// (`episode_seed(seed, k)` for the batch's episode `k`).
///
/// World 0 keeps the world seed itself, so it plans exactly as an `ApfTeam` reset with the seed
/// of a single env's `reset(seed)`; the other worlds mix in their index (the same SplitMix mix
/// as [`episode_seed`]) so that no two worlds sample the same escape roadmaps.
pub fn apf_seed(world_seed: u64, index: usize) -> u64 {
    episode_seed(world_seed, index as u64)
}

/// One world's planners and the episode they were reset for.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
struct Follower {
    team: ApfTeam,
    /// `BatchWorld::episodes_started` when the team was last reset (`None`: never).
    started: Option<u64>,
}

/// The paper's APF planner acting for every UAV of every world of a [`BatchWorld`] in one call,
/// the worlds planned in parallel on the batch's own pool.
///
/// World `i` has one [`ApfTeam`]; whenever that world starts an episode (a reset or an
/// auto-reset), its team is reset with [`apf_seed`]`(episode_seed(seed, k), i)`, `k` being the
/// world's episode. So the planners of world `i` act exactly as an `ApfTeam` on a single
/// `World::reset_indexed(episode_seed(seed, k), i)` with that seed, whatever N or the threads.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct BatchApf {
    followers: Vec<Follower>,
    num_agents: usize,
}

impl std::fmt::Debug for BatchApf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BatchApf")
            .field("num_worlds", &self.followers.len())
            .field("num_agents", &self.num_agents)
            .finish()
    }
}

impl BatchApf {
    /// Planners for every world of `batch` (reset lazily, at the first [`act`](Self::act)).
    pub fn new(batch: &BatchWorld) -> BatchApf {
        let num_agents = batch.num_agents();
        let followers = (0..batch.num_worlds())
            .map(|_| Follower {
                team: ApfTeam::new(num_agents, 0),
                started: None,
            })
            .collect();
        BatchApf {
            followers,
            num_agents,
        }
    }

    /// Every world's planner state and the episode it was reset for, as versioned bytes
    /// ([`crate::snapshot`]); restore it next to the batch's own snapshot.
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        crate::snapshot::encode(crate::snapshot::Kind::BatchApf, self)
    }

    /// The planners of `bytes` (from [`snapshot`](Self::snapshot)); [`act`](Self::act) checks
    /// them against the batch they are used with. Errors: [`Error::Snapshot`].
    pub fn from_snapshot(bytes: &[u8]) -> Result<BatchApf> {
        let planners: BatchApf = crate::snapshot::decode(crate::snapshot::Kind::BatchApf, bytes)?;
        for follower in &planners.followers {
            follower.team.check_restorable(Some(planners.num_agents))?;
        }
        Ok(planners)
    }

    /// Number of worlds planned for.
    pub fn num_worlds(&self) -> usize {
        self.followers.len()
    }

    /// World `index`'s planners (their modes, roadmaps, …).
    pub fn team(&self, index: usize) -> Option<&ApfTeam> {
        self.followers.get(index).map(|f| &f.team)
    }

    /// One decision for every UAV of every world: writes the `(n, r)` normalised env actions,
    /// world-major, into `actions` (zeros for disabled UAVs). Worlds whose actions the batch will
    /// ignore (about to auto-reset) are planned too; that is harmless, as their team is reset
    /// with the world's next episode.
    pub fn act(&mut self, batch: &BatchWorld, actions: &mut [[f64; 4]]) -> Result<()> {
        let (n, r) = (self.followers.len(), self.num_agents);
        if batch.num_worlds() != n || batch.num_agents() != r {
            return Err(Error::param(
                "batch",
                format!(
                    "has {} worlds × {} UAVs, these planners are for {n} × {r}",
                    batch.num_worlds(),
                    batch.num_agents()
                ),
            ));
        }
        if actions.len() != n * r {
            return Err(Error::param(
                "actions",
                format!("expected {} actions, got {}", n * r, actions.len()),
            ));
        }
        let seed = batch.seed();
        let followers = &mut self.followers;
        batch.install(|| {
            followers
                .par_iter_mut()
                .zip(actions.par_chunks_mut(r))
                .enumerate()
                .try_for_each(|(i, (follower, out))| {
                    let started = batch.episodes_started(i)?;
                    if follower.started != Some(started) {
                        let world_seed = episode_seed(seed, batch.episode(i)?);
                        follower.team.reset(apf_seed(world_seed, i));
                        follower.started = Some(started);
                    }
                    follower.team.act(batch.world(i)?, out)
                })
        })?
    }
}
