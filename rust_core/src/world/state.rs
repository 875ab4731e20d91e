//! The world's data: what no episode changes (shared between clones), the per-episode state of
//! each UAV and of the world, the index checks, and the obstacle groups the queries scan.
use std::sync::Arc;

use parry3d_f64::na::{Isometry3, Vector3};
use rand_chacha::ChaCha8Rng;

use super::beliefs::SharedBeliefs;
use super::contact::{CollisionWith, PairScratch};
use super::dwell::DwellTimer;
use super::episode_totals::EpisodeTotals;
use super::knowledge::Knowledge;
use super::motion::ObstacleMotion;
use crate::flight::{CommandKind, Vehicle};
use crate::geometry::{planar_pose, BroadPhase, Geometry, ObstacleSet, Workspace};
use crate::scenario::{Compiled, Scenario};
use crate::{Error, Result};

/// Everything about a world that no episode changes (shared between clones; cloned whole only
/// for an imagined copy's geometry).
#[derive(Clone)]
pub(super) struct Fixed {
    pub(super) compiled: Compiled,
    pub(super) workspace: Workspace,
    /// Scenario indices of the static obstacles, and their shapes, poses and broad phase.
    pub(super) static_ids: Vec<usize>,
    pub(super) static_shapes: Vec<Geometry>,
    pub(super) static_poses: Vec<Isometry3<f64>>,
    pub(super) static_phase: BroadPhase,
    /// Scenario indices of the moving obstacles, their shapes, start poses and box half-sizes.
    pub(super) moving_ids: Vec<usize>,
    pub(super) moving_shapes: Vec<Geometry>,
    pub(super) moving_start: Vec<Isometry3<f64>>,
    pub(super) moving_half: Vec<Vector3<f64>>,
    pub(super) target_poses: Vec<Isometry3<f64>>,
    pub(super) target_phase: BroadPhase,
    /// Beliefs at the priors with their values (cloned at every reset instead of recomputed).
    pub(super) initial_beliefs: SharedBeliefs,
    /// Vehicles as built from the scenario (cloned at every reset).
    pub(super) vehicles: Vec<Vehicle>,
    /// The scenario as TOML, written once: snapshots carry it, restores compare against it.
    pub(super) scenario_toml: String,
}

/// The per-episode state of one UAV.
#[derive(Clone)]
pub(super) struct UavState {
    pub(super) vehicle: Vehicle,
    /// `vehicle.configuration()` and its planar pose, refreshed once after every physics
    /// sub-step (each costs trigonometry; collisions, discovery and sensing all reuse them).
    pub(super) configuration: [f64; 4],
    pub(super) pose: Isometry3<f64>,
    pub(super) command: CommandKind,
    pub(super) alive: bool,
    pub(super) collision: Option<CollisionWith>,
    pub(super) dwell: DwellTimer,
    pub(super) distance_flown: f64,
    pub(super) information_gain: f64,
    pub(super) measurements: u32,
}

impl UavState {
    pub(super) fn refresh_pose(&mut self) {
        self.configuration = self.vehicle.configuration();
        self.pose = planar_pose(&self.configuration);
    }
}

/// The multi-UAV world: build it from a [`Scenario`], [`reset`](Self::reset) it with a seed,
/// [`step`](Self::step) it with one normalised action per UAV. Cloning copies the episode state
/// and shares the immutable parts. Same scenario and seed ⇒ bit-identical episodes.
#[derive(Clone)]
pub struct World {
    pub(super) scenario: Arc<Scenario>,
    pub(super) fixed: Arc<Fixed>,
    pub(super) uavs: Vec<UavState>,
    pub(super) moving_poses: Vec<Isometry3<f64>>,
    pub(super) moving_motion: Vec<ObstacleMotion>,
    pub(super) moving_phase: BroadPhase,
    pub(super) target_known: Vec<bool>,
    pub(super) obstacle_known: Vec<bool>,
    pub(super) true_classes: Vec<i64>,
    pub(super) beliefs: SharedBeliefs,
    /// The team's knowledge (the union of everything any UAV learned): one PMF per target.
    /// `measured_by[uav * num_targets + target]`.
    pub(super) measured_by: Vec<bool>,
    pub(super) measurements: u64,
    /// Readings of a target the team had already resolved (`communication.resolved_entropy`).
    pub(super) redundant_measurements: u64,
    /// Each UAV's own knowledge (`communication.mode` `range` or `local`); `None` in `central`.
    pub(super) knowledge: Option<Box<Knowledge>>,
    pub(super) rng: ChaCha8Rng,
    /// Each UAV's totals over the episode so far, and the last step's rewards.
    pub(super) totals: EpisodeTotals,
    pub(super) last_rewards: Vec<f64>,
    pub(super) steps: u64,
    pub(super) terminated: bool,
    pub(super) truncated: bool,
    pub(super) scratch: Vec<usize>,
    pub(super) scratch_completed: Vec<usize>,
    pub(super) scratch_in_view: Vec<usize>,
    /// The UAV start bodies `(centre, radius)` drawn so far in a reset.
    pub(super) scratch_starts: Vec<([f64; 3], f64)>,
    pub(super) pair_scratch: PairScratch,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("scenario", &self.scenario.name)
            .field("steps", &self.steps)
            .field("alive", &self.alive())
            .field("total_entropy", &self.total_entropy())
            .finish()
    }
}

/// The error of an index outside `0..len` (cold: kept out of the inlined checks).
#[cold]
fn out_of_range(field: &str, index: usize, len: usize) -> Error {
    Error::param(field, format!("index {index} is outside 0..{len}"))
}

impl World {
    #[inline]
    pub(super) fn check_uav(&self, uav: usize) -> Result<()> {
        if uav >= self.uavs.len() {
            return Err(out_of_range("uav", uav, self.uavs.len()));
        }
        Ok(())
    }

    #[inline]
    pub(super) fn check_target(&self, target: usize) -> Result<()> {
        if target >= self.true_classes.len() {
            return Err(out_of_range("target", target, self.true_classes.len()));
        }
        Ok(())
    }

    #[inline]
    pub(super) fn check_obstacle(&self, obstacle: usize) -> Result<()> {
        if obstacle >= self.num_obstacles() {
            return Err(out_of_range("obstacle", obstacle, self.num_obstacles()));
        }
        Ok(())
    }
}

/// Refits the moving obstacles' broad phase to their poses `moving_poses`.
pub(super) fn rebuild_moving_phase(
    fixed: &Fixed,
    moving_poses: &[Isometry3<f64>],
    phase: &mut BroadPhase,
) {
    phase.rebuild(
        fixed
            .moving_shapes
            .iter()
            .zip(moving_poses)
            .map(|(s, p)| s.aabb(p)),
    );
}

/// The static and the moving obstacles as the two groups the collision query scans (each with
/// the scenario indices of its members).
pub(super) fn obstacle_groups<'a>(
    fixed: &'a Fixed,
    moving_poses: &'a [Isometry3<f64>],
    moving_phase: &'a BroadPhase,
) -> [(ObstacleSet<'a>, &'a [usize]); 2] {
    [
        (
            ObstacleSet {
                shapes: &fixed.static_shapes,
                poses: &fixed.static_poses,
                broad_phase: &fixed.static_phase,
            },
            fixed.static_ids.as_slice(),
        ),
        (
            ObstacleSet {
                shapes: &fixed.moving_shapes,
                poses: moving_poses,
                broad_phase: moving_phase,
            },
            fixed.moving_ids.as_slice(),
        ),
    ]
}
