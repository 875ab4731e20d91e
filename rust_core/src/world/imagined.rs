//! Imagined copies of a world: what its team knows, for planners that simulate ahead (the
//! look-ahead's rollouts). A copy holds nothing the team could not know: every object no UAV
//! has discovered is parked out of reach (it can be neither met, seen, found nor in a line of
//! sight), and the hidden classes are redrawn from the team's beliefs (root sampling).
use std::sync::Arc;

use parry3d_f64::na::{Isometry3, Translation3, Vector3};

use super::motion::ObstacleMotion;
use super::state::{rebuild_moving_phase, Fixed, World};
use crate::geometry::BroadPhase;
use crate::info::sample_pmf_index;
use crate::seeding::episode_rng;
use crate::{Error, Result};

/// How far below its place (m) an object the team does not know is parked in an imagined copy:
/// beyond every detection range, FOV, body, radio link and line of sight of any workspace the
/// engine accepts (the workspace and budgets are bounded far below this).
const PARKING_DEPTH: f64 = 1e7;

/// Stream of an imagined copy's generator, apart from the worlds' (`0..num_envs`) streams.
const IMAGINED_STREAM: u64 = 0x494d_4147_494e_4544; // "IMAGINED"

/// `pose` moved [`PARKING_DEPTH`] down.
fn parked(pose: &Isometry3<f64>) -> Isometry3<f64> {
    Translation3::from(Vector3::new(0.0, 0.0, -PARKING_DEPTH)) * pose
}

/// The fixed part of the imagined copies of one world for one state of its team's knowledge:
/// the world's, with every target and fixed obstacle the team does not know parked. Built once
/// per change of knowledge ([`World::known_geometry`]), shared by every copy made from it.
#[derive(Clone)]
pub(crate) struct KnownGeometry {
    fixed: Arc<Fixed>,
    /// The world's own fixed part (identity: the geometry belongs to that world).
    of: Arc<Fixed>,
    target_known: Vec<bool>,
    obstacle_known: Vec<bool>,
}

impl std::fmt::Debug for KnownGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KnownGeometry")
            .field(
                "targets_known",
                &self.target_known.iter().filter(|k| **k).count(),
            )
            .field(
                "obstacles_known",
                &self.obstacle_known.iter().filter(|k| **k).count(),
            )
            .finish()
    }
}

impl KnownGeometry {
    /// Whether this geometry is `world`'s for what its team knows now.
    pub(crate) fn fits(&self, world: &World) -> bool {
        Arc::ptr_eq(&self.of, &world.fixed)
            && self.target_known == world.target_known
            && self.obstacle_known == world.obstacle_known
    }
}

impl World {
    /// The fixed part of imagined copies for what the team knows now: `cached` itself when it
    /// [fits](KnownGeometry::fits), else built anew (shapes are shared, poses and broad phases
    /// rebuilt: about a millisecond for hundreds of objects).
    pub(crate) fn known_geometry(&self, cached: Option<&KnownGeometry>) -> KnownGeometry {
        if let Some(cached) = cached.filter(|g| g.fits(self)) {
            return cached.clone();
        }
        let mut fixed: Fixed = (*self.fixed).clone();
        for (s, &o) in fixed.static_ids.iter().enumerate() {
            if !self.obstacle_known[o] {
                fixed.static_poses[s] = parked(&fixed.static_poses[s]);
            }
        }
        for (m, &o) in fixed.moving_ids.iter().enumerate() {
            if !self.obstacle_known[o] {
                fixed.moving_start[m] = parked(&fixed.moving_start[m]);
            }
        }
        for t in 0..fixed.target_poses.len() {
            if !self.target_known[t] {
                fixed.target_poses[t] = parked(&fixed.target_poses[t]);
            }
        }
        fixed.static_phase = BroadPhase::new(
            fixed
                .static_shapes
                .iter()
                .zip(&fixed.static_poses)
                .map(|(s, p)| s.aabb(p))
                .collect(),
        );
        fixed.target_phase = BroadPhase::new(
            fixed
                .compiled
                .target_shapes
                .iter()
                .zip(&fixed.target_poses)
                .map(|(s, p)| s.aabb(p))
                .collect(),
        );
        KnownGeometry {
            fixed: Arc::new(fixed),
            of: Arc::clone(&self.fixed),
            target_known: self.target_known.clone(),
            obstacle_known: self.obstacle_known.clone(),
        }
    }

    /// An imagined copy of this world for its team: this world's state over `geometry`'s fixed
    /// part (which must [fit](KnownGeometry::fits) it, else [`Error::InvalidState`]), every
    /// moving obstacle the team does not know parked and still, every hidden class redrawn from
    /// the team's belief of its target (the union of what the UAVs learned), and a generator of
    /// its own seeded by `seed`, which draws the known targets' classes (in target order; the
    /// unknown ones get class 1, never read) and then runs the
    /// copy's physics and readings. Nothing of it depends on the true classes, on where the
    /// undiscovered objects are or on this world's generator.
    pub(crate) fn imagined(&self, geometry: &KnownGeometry, seed: u64) -> Result<World> {
        if !geometry.fits(self) {
            return Err(Error::InvalidState(
                "the known geometry was built for another world or other knowledge".into(),
            ));
        }
        let mut copy = self.clone();
        copy.fixed = Arc::clone(&geometry.fixed);
        for (m, &o) in geometry.fixed.moving_ids.iter().enumerate() {
            if !self.obstacle_known[o] {
                copy.moving_poses[m] = parked(&self.moving_poses[m]);
                copy.moving_motion[m] = ObstacleMotion::Static;
            }
        }
        rebuild_moving_phase(&copy.fixed, &copy.moving_poses, &mut copy.moving_phase);
        copy.rng = episode_rng(seed, IMAGINED_STREAM);
        // Only the known targets draw: a draw per unknown target would shift the copy's stream
        // by their count. An unknown target's class is never read (it is parked out of reach).
        for t in 0..copy.true_classes.len() {
            copy.true_classes[t] = if self.target_known[t] {
                let belief = copy.beliefs.belief(t).probabilities();
                sample_pmf_index(belief, &mut copy.rng) as i64 + 1
            } else {
                1
            };
        }
        Ok(copy)
    }

    /// A privileged copy of this world, for planners given what the team cannot know (the
    /// look-ahead's ceiling, `LookaheadParams::privileged`): this world's state as it is (the
    /// true hidden classes, every object where it is), with a generator of its own seeded by
    /// `seed` (from the same stream as the imagined copies') that runs the copy's physics and
    /// readings, so that copies of other seeds differ where the world is random.
    pub(crate) fn reseeded(&self, seed: u64) -> World {
        let mut copy = self.clone();
        copy.rng = episode_rng(seed, IMAGINED_STREAM);
        copy
    }

    /// Distance flown by the whole team in this episode, m (the sum over its UAVs).
    pub(crate) fn team_distance_flown(&self) -> f64 {
        self.uavs.iter().map(|u| u.distance_flown).sum()
    }
}
