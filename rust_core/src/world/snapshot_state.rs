//! What a world's snapshot saves of its episode, owned (for reading) or borrowed (writing).
use parry3d_f64::na::Isometry3;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::beliefs::SharedBeliefs;
use super::contact::CollisionWith;
use super::dwell::DwellTimer;
use super::motion::ObstacleMotion;
use super::state::World;
use crate::flight::{CommandKind, VehicleMotion};

/// The per-episode state of one UAV.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct UavSnapshot {
    pub(super) motion: VehicleMotion,
    pub(super) command: CommandKind,
    pub(super) alive: bool,
    pub(super) collision: Option<CollisionWith>,
    pub(super) dwell: DwellTimer,
    pub(super) distance_flown: f64,
    pub(super) information_gain: f64,
    pub(super) measurements: u32,
}

/// A world's episode state, without its scenario (a batch stores the scenario once).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct WorldState {
    pub(super) uavs: Vec<UavSnapshot>,
    pub(super) moving_poses: Vec<Isometry3<f64>>,
    pub(super) moving_motion: Vec<ObstacleMotion>,
    pub(super) target_known: Vec<bool>,
    pub(super) obstacle_known: Vec<bool>,
    pub(super) true_classes: Vec<i64>,
    pub(super) beliefs: SharedBeliefs,
    pub(super) measured_by: Vec<bool>,
    pub(super) measurements: u64,
    pub(super) rng: ChaCha8Rng,
    pub(super) steps: u64,
    pub(super) terminated: bool,
    pub(super) truncated: bool,
}

/// [`WorldState`] borrowed from a world, for writing: the same fields in the same order, so the
/// same bytes, without copying the beliefs.
#[derive(Serialize)]
pub(crate) struct WorldStateRef<'a> {
    pub(super) uavs: Vec<UavSnapshot>,
    pub(super) moving_poses: &'a [Isometry3<f64>],
    pub(super) moving_motion: &'a [ObstacleMotion],
    pub(super) target_known: &'a [bool],
    pub(super) obstacle_known: &'a [bool],
    pub(super) true_classes: &'a [i64],
    pub(super) beliefs: &'a SharedBeliefs,
    pub(super) measured_by: &'a [bool],
    pub(super) measurements: u64,
    pub(super) rng: &'a ChaCha8Rng,
    pub(super) steps: u64,
    pub(super) terminated: bool,
    pub(super) truncated: bool,
}

impl World {
    pub(super) fn uav_snapshots(&self) -> Vec<UavSnapshot> {
        self.uavs
            .iter()
            .map(|u| UavSnapshot {
                motion: u.vehicle.motion(),
                command: u.command,
                alive: u.alive,
                collision: u.collision,
                dwell: u.dwell.clone(),
                distance_flown: u.distance_flown,
                information_gain: u.information_gain,
                measurements: u.measurements,
            })
            .collect()
    }

    /// The episode state (no scenario) borrowed for writing (see [`WorldStateRef`]).
    pub(crate) fn episode_state_ref(&self) -> WorldStateRef<'_> {
        WorldStateRef {
            uavs: self.uav_snapshots(),
            moving_poses: &self.moving_poses,
            moving_motion: &self.moving_motion,
            target_known: &self.target_known,
            obstacle_known: &self.obstacle_known,
            true_classes: &self.true_classes,
            beliefs: &self.beliefs,
            measured_by: &self.measured_by,
            measurements: self.measurements,
            rng: &self.rng,
            steps: self.steps,
            terminated: self.terminated,
            truncated: self.truncated,
        }
    }

    /// The episode state (no scenario), as a copy.
    #[cfg(test)]
    pub(crate) fn episode_state(&self) -> WorldState {
        WorldState {
            uavs: self.uav_snapshots(),
            moving_poses: self.moving_poses.clone(),
            moving_motion: self.moving_motion.clone(),
            target_known: self.target_known.clone(),
            obstacle_known: self.obstacle_known.clone(),
            true_classes: self.true_classes.clone(),
            beliefs: self.beliefs.clone(),
            measured_by: self.measured_by.clone(),
            measurements: self.measurements,
            rng: self.rng.clone(),
            steps: self.steps,
            terminated: self.terminated,
            truncated: self.truncated,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::snapshot::{encode_with_tails, Kind};
    use crate::world::snapshot::WorldSnapshot;
    use crate::world::snapshot_forgery::mid_episode;

    #[test]
    fn the_borrowed_encoding_writes_the_bytes_of_the_owned_state() {
        for name in ["paper_single", "paper_heterogeneous"] {
            let world = mid_episode(name);
            let owned = WorldSnapshot {
                scenario_toml: world.scenario_toml().to_owned(),
                state: world.episode_state(),
            };
            let bytes = encode_with_tails(
                Kind::World,
                &owned,
                &world.episode_extras(),
                world.episode_totals(),
            )
            .unwrap();
            assert_eq!(world.snapshot().unwrap(), bytes, "{name}");
        }
    }
}
