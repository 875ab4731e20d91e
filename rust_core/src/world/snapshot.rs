//! World snapshots: the complete episode state of a [`World`] as versioned bytes
//! ([`crate::snapshot`]), restorable in place (cheap branching for look-ahead planners) or into a
//! new world (pickling, another process). This file holds the entry points and the bytes' layout.
//!
//! The scenario travels as its TOML text (its canonical, validated form); the episode state
//! (`snapshot_state.rs`: vehicles, controller/smoother state, beliefs and their caches, dwell
//! counters, moving obstacles, discovery flags, the generator, step counters) as serde structs.
//! Derived data (poses, broad phases, shapes, sensor matrices) is rebuilt from the scenario, never
//! read from the bytes, so restored state is checked against the world it goes into
//! (`snapshot_checks.rs`) before it is installed (`snapshot_install.rs`).
use serde::{Deserialize, Serialize};

use super::knowledge_snapshot::WorldExtras;
use super::snapshot_state::WorldState;
use super::state::World;
use crate::scenario::Scenario;
use crate::snapshot::{decode_with_tails, encode_with_tails, Kind};
use crate::world::EpisodeTotals;
use crate::{Error, Result};

/// What [`World::snapshot`] writes (`S`: `&str`, borrowed from the bytes when reading; `String`
/// where the tests edit it; `W`: the state, borrowed when writing).
#[derive(Serialize, Deserialize)]
pub(super) struct WorldSnapshot<S = String, W = WorldState> {
    pub(super) scenario_toml: S,
    pub(super) state: W,
}

/// A world's snapshot as read: the state, then its two tails (extras, episode totals).
type WorldSnapshotRead<'a> = (
    WorldSnapshot<&'a str>,
    Option<WorldExtras>,
    Option<EpisodeTotals>,
);

/// The scenario of a snapshot (its TOML re-validated); a bad one is a corrupt snapshot.
pub(crate) fn snapshot_scenario(toml: &str) -> Result<Scenario> {
    Scenario::from_toml(toml).map_err(|e| Error::Snapshot(format!("its scenario: {e}")))
}

impl World {
    /// The scenario as TOML text (computed once per world build).
    pub(crate) fn scenario_toml(&self) -> &str {
        &self.fixed.scenario_toml
    }

    /// The complete episode state as versioned bytes (see [`crate::snapshot`]): restoring them
    /// with [`restore`](Self::restore) or [`from_snapshot`](Self::from_snapshot) continues
    /// bit-identically under the same actions.
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        let snapshot = WorldSnapshot {
            scenario_toml: self.fixed.scenario_toml.as_str(),
            state: self.episode_state_ref(),
        };
        encode_with_tails(
            Kind::World,
            &snapshot,
            &self.episode_extras_ref(),
            self.episode_totals(),
        )
    }

    /// A new world in the state of `bytes` (from [`snapshot`](Self::snapshot)).
    /// Errors: [`Error::Snapshot`] (another format version, truncated or corrupted bytes, a state
    /// that does not fit its scenario).
    pub fn from_snapshot(bytes: &[u8]) -> Result<World> {
        let (snapshot, extras, totals): WorldSnapshotRead<'_> =
            decode_with_tails(Kind::World, bytes)?;
        let scenario = snapshot_scenario(snapshot.scenario_toml)?;
        let mut world = World::new(scenario).map_err(|e| Error::Snapshot(e.to_string()))?;
        world.set_episode_state_and_totals(snapshot.state, extras, totals)?;
        Ok(world)
    }

    /// Puts this world in the state of `bytes`. When the snapshot's scenario is this world's, only
    /// the episode state is replaced (no shape, sensor or vehicle is rebuilt); otherwise the world
    /// becomes one of the snapshot's scenario. Errors as [`from_snapshot`](Self::from_snapshot),
    /// and then the world is left as it was.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        // The scenario text is read in place from `bytes` (no copy to compare it).
        let (snapshot, extras, totals): WorldSnapshotRead<'_> =
            decode_with_tails(Kind::World, bytes)?;
        if snapshot.scenario_toml == self.fixed.scenario_toml {
            return self.set_episode_state_and_totals(snapshot.state, extras, totals);
        }
        let scenario = snapshot_scenario(snapshot.scenario_toml)?;
        let mut world = World::new(scenario).map_err(|e| Error::Snapshot(e.to_string()))?;
        world.set_episode_state_and_totals(snapshot.state, extras, totals)?;
        *self = world;
        Ok(())
    }
}
