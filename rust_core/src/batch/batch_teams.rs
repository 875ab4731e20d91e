use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::episode_seed::episode_seed;
use super::vector_world::BatchWorld;
use crate::policies::{ApfTeam, LookaheadTeam, TeamPolicy};
use crate::{Error, Result};

/// The seed of the team of world `index` in an episode whose world seed is `world_seed`
/// (`episode_seed(seed, k)` for the batch's episode `k`).
///
/// World 0 keeps the world seed itself, so it plans exactly as a team reset with the seed of a
/// single env's `reset(seed)`; the other worlds mix in their index (the same SplitMix mix as
/// [`episode_seed`]) so that no two worlds sample the same escape roadmaps or route orderings.
pub fn apf_seed(world_seed: u64, index: usize) -> u64 {
    episode_seed(world_seed, index as u64)
}

/// One world's team policy and the episode it was reset for.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
struct Member<P> {
    team: P,
    /// `BatchWorld::episodes_started` when the team was last reset (`None`: never).
    started: Option<u64>,
}

/// A [`TeamPolicy`] acting for every UAV of every world of a [`BatchWorld`] in one call, the
/// worlds planned in parallel on the batch's own pool: the APF planner
/// ([`ApfTeam`](crate::policies::ApfTeam)) and the grid baselines alike.
///
/// World `i`'s team is reset whenever that world starts an episode, with
/// [`apf_seed`]`(episode_seed(seed, k), i)` for its episode `k` (the world seed itself for world
/// 0), so it acts exactly as a single team reset with that seed on
/// `World::reset_indexed(episode_seed(seed, k), i)`, whatever N or the thread count.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct BatchTeams<P: TeamPolicy> {
    members: Vec<Member<P>>,
    num_agents: usize,
}

impl<P: TeamPolicy> std::fmt::Debug for BatchTeams<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BatchTeams")
            .field("num_envs", &self.members.len())
            .field("num_agents", &self.num_agents)
            .finish()
    }
}

impl<P: TeamPolicy> BatchTeams<P> {
    /// One team per world of `batch`, made by `make` (reset lazily, at the first `act`).
    pub fn new(batch: &BatchWorld, make: impl Fn() -> Result<P>) -> Result<Self> {
        let members = (0..batch.num_envs())
            .map(|_| {
                Ok(Member {
                    team: make()?,
                    started: None,
                })
            })
            .collect::<Result<_>>()?;
        Ok(BatchTeams {
            members,
            num_agents: batch.num_agents(),
        })
    }

    /// Number of worlds planned for.
    pub fn num_envs(&self) -> usize {
        self.members.len()
    }

    /// World `index`'s team.
    pub fn team(&self, index: usize) -> Option<&P> {
        self.members.get(index).map(|m| &m.team)
    }

    /// One decision for every UAV of every world: the `(n, r)` normalised env actions,
    /// world-major, into `actions` (zeros for disabled UAVs).
    pub fn act(&mut self, batch: &BatchWorld, actions: &mut [[f64; 4]]) -> Result<()> {
        self.act_worlds(batch, actions, None)
    }

    /// [`act`](Self::act), the worlds planned on the batch's pool while the calling thread asks
    /// `interrupted` every [`POLL_INTERVAL`](super::POLL_INTERVAL) whether to stop; each team
    /// polls the flag it sets. Stopped, it returns [`Error::Interrupted`] and every team is put
    /// back as it was ([`TeamPolicy::set_progress`]): the teams decide afterwards exactly as if
    /// the call had not been made.
    pub fn act_interruptible(
        &mut self,
        batch: &BatchWorld,
        actions: &mut [[f64; 4]],
        interrupted: &mut dyn FnMut() -> bool,
    ) -> Result<()> {
        self.act_worlds(batch, actions, Some(interrupted))
    }

    fn act_worlds(
        &mut self,
        batch: &BatchWorld,
        actions: &mut [[f64; 4]],
        interrupted: Option<&mut dyn FnMut() -> bool>,
    ) -> Result<()> {
        let (n, r) = (self.members.len(), self.num_agents);
        if batch.num_envs() != n || batch.num_agents() != r {
            return Err(Error::param(
                "batch",
                format!(
                    "has {} worlds × {} UAVs, these teams are for {n} × {r}",
                    batch.num_envs(),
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
        let before: Vec<_> = match interrupted {
            Some(_) => (self.members.iter())
                .map(|m| (m.started, m.team.progress()))
                .collect(),
            None => Vec::new(),
        };
        let stop = AtomicBool::new(false);
        let members = &mut self.members;
        let act_all = || {
            members
                .par_iter_mut()
                .zip(actions.par_chunks_mut(r))
                .enumerate()
                .try_for_each(|(i, (member, out))| {
                    // Stopped: the worlds not yet planned are not started (a team that does not
                    // poll, as the APF's, would otherwise finish every world first).
                    if stop.load(Ordering::Relaxed) {
                        return Err(Error::Interrupted);
                    }
                    let started = batch.episodes_started(i)?;
                    if member.started != Some(started) {
                        let world_seed = episode_seed(seed, batch.episode(i)?);
                        member.team.reset(apf_seed(world_seed, i));
                        member.started = Some(started);
                    }
                    let mut stopped = || stop.load(Ordering::Relaxed);
                    member
                        .team
                        .act_interruptible(batch.world(i)?, out, &mut stopped)
                })
        };
        let Some(interrupted) = interrupted else {
            return batch.install(act_all)?;
        };
        let result = batch.install_interruptible(act_all, interrupted, &stop)?;
        if stop.load(Ordering::Relaxed) || matches!(result, Err(Error::Interrupted)) {
            // A team reset in this call is reset again by the next (its start is put back).
            for (member, (started, progress)) in self.members.iter_mut().zip(before) {
                member.started = started;
                member.team.set_progress(progress);
            }
            return Err(Error::Interrupted);
        }
        result
    }
}

impl BatchTeams<ApfTeam> {
    /// Every world's planner state and the episode it was reset for, as versioned bytes
    /// ([`crate::snapshot`]); restore it next to the batch's own snapshot.
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        crate::snapshot::encode(crate::snapshot::Kind::BatchApf, self)
    }

    /// The planners of `bytes` (from [`snapshot`](Self::snapshot)); `act` checks them against
    /// the batch they are used with. Errors: [`Error::Snapshot`].
    pub fn from_snapshot(bytes: &[u8]) -> Result<Self> {
        let teams: Self = crate::snapshot::decode(crate::snapshot::Kind::BatchApf, bytes)?;
        for member in &teams.members {
            member.team.check_restorable(Some(teams.num_agents))?;
        }
        Ok(teams)
    }
}

impl BatchTeams<LookaheadTeam> {
    /// Every world's look-ahead planner (its parameters, seed, goals, holds and counts; not the
    /// caches of the fixed geometry, rebuilt the same) and the episode it was reset for, as
    /// versioned bytes ([`crate::snapshot`]); restore it next to the batch's own snapshot. When
    /// a team is privileged the flags of every team follow as the snapshot's tail (the fair
    /// teams' snapshots have none, as before the flag existed).
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        let kind = crate::snapshot::Kind::BatchLookahead;
        let privileged: Vec<bool> = self
            .members
            .iter()
            .map(|m| m.team.params().privileged)
            .collect();
        if privileged.iter().any(|&p| p) {
            crate::snapshot::encode_with_tail(kind, self, &privileged)
        } else {
            crate::snapshot::encode(kind, self)
        }
    }

    /// The planners of `bytes` (from [`snapshot`](Self::snapshot)); `act` checks them against
    /// the batch they are used with (and each team its goals against the world at its next
    /// decision). Errors: [`Error::Snapshot`].
    pub fn from_snapshot(bytes: &[u8]) -> Result<Self> {
        let (mut teams, privileged): (Self, Option<Vec<bool>>) =
            crate::snapshot::decode_with_tail(crate::snapshot::Kind::BatchLookahead, bytes)?;
        if let Some(flags) = privileged {
            if flags.len() != teams.members.len() {
                return Err(Error::Snapshot(format!(
                    "privileged flags for {} look-ahead teams, {} teams",
                    flags.len(),
                    teams.members.len()
                )));
            }
            for (member, flag) in teams.members.iter_mut().zip(flags) {
                member.team.set_privileged(flag);
            }
        }
        for member in &teams.members {
            if member.team.goals().len() != teams.num_agents {
                return Err(Error::Snapshot(format!(
                    "a look-ahead team plans for {} UAVs, the teams for {}",
                    member.team.goals().len(),
                    teams.num_agents
                )));
            }
        }
        Ok(teams)
    }
}
