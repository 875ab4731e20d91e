//! What touches what, as pure geometric queries (no world state): the kinds of collision, a UAV
//! body against the ground, the workspace and the obstacles, and the touching pairs of UAV
//! bodies. The world's collision step (`collision.rs`), its state and its events build on it.
use parry3d_f64::na::{Isometry3, Point3};
use parry3d_f64::query::intersection_test;

use crate::geometry::{Geometry, ObstacleSet, Workspace};

/// What a UAV collided with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CollisionWith {
    /// Obstacle by its scenario index.
    Obstacle(usize),
    /// Another UAV by its index.
    Uav(usize),
    /// The body reached the ground (the workspace's lower z face).
    Ground,
    /// The body's centre left the workspace box (sides or top).
    OutOfBounds,
    /// The vehicle's flight diverged (non-finite or runaway state, see
    /// [`Vehicle::substep`](crate::flight::Vehicle::substep)): it is disabled where it last was
    /// sound. Reported as a collision so that every consumer (rewards, termination, events) treats
    /// it like one; its kind tells it apart.
    Diverged,
}

/// The first collision of a UAV body at `body_pose` against the ground, the workspace and the
/// obstacle sets, each paired with the scenario index of its obstacles (the lowest scenario index
/// among overlapping obstacles is reported, for determinism), or None.
pub(crate) fn environment_collision(
    body: &Geometry,
    body_pose: &Isometry3<f64>,
    workspace: &Workspace,
    groups: &[(ObstacleSet<'_>, &[usize])],
    scratch: &mut Vec<usize>,
) -> Option<CollisionWith> {
    let aabb = body.aabb(body_pose);
    let mut hit: Option<usize> = None;
    for (group, scenario_index) in groups {
        group.broad_phase.overlaps_sorted(&aabb, scratch);
        for &local in scratch.iter() {
            let touching = intersection_test(
                &group.shapes[local].placed(&group.poses[local]),
                group.shapes[local].shape(),
                &body.placed(body_pose),
                body.shape(),
            )
            .unwrap_or(true);
            let index = scenario_index[local];
            if touching && hit.is_none_or(|h| index < h) {
                hit = Some(index);
            }
        }
    }
    if let Some(index) = hit {
        return Some(CollisionWith::Obstacle(index));
    }
    if aabb.mins.z <= workspace.ground() {
        return Some(CollisionWith::Ground);
    }
    if !workspace.contains_point(&Point3::from(body_pose.translation.vector)) {
        return Some(CollisionWith::OutOfBounds);
    }
    None
}

/// Reusable buffers of [`uav_pairs`]: its input (`bodies`: each live UAV's index and body pose),
/// its sort order and its output (`pairs`).
#[derive(Debug, Clone, Default)]
pub(crate) struct PairScratch {
    pub bodies: Vec<(usize, Isometry3<f64>)>,
    order: Vec<(f64, f64, usize)>,
    pub pairs: Vec<(usize, usize)>,
}

/// All pairs `(i, j)`, `i < j`, of the live UAV bodies in `scratch.bodies` (UAV `i`'s shape is
/// `shapes[i]`) that touch, into `scratch.pairs`, by sweep and prune along x (sort by the box's
/// lower x, then test only boxes whose x-intervals overlap): near-linear in the number of UAVs
/// when they are spread out.
pub(crate) fn uav_pairs(shapes: &[Geometry], scratch: &mut PairScratch) {
    let PairScratch {
        bodies,
        order,
        pairs,
    } = scratch;
    pairs.clear();
    order.clear();
    order.extend(bodies.iter().enumerate().map(|(k, (i, pose))| {
        let aabb = shapes[*i].aabb(pose);
        (aabb.mins.x, aabb.maxs.x, k)
    }));
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    for (n, &(_, max_x, a)) in order.iter().enumerate() {
        for &(min_x, _, b) in &order[n + 1..] {
            if min_x > max_x {
                break;
            }
            let (ia, pa) = &bodies[a];
            let (ib, pb) = &bodies[b];
            let (ga, gb) = (&shapes[*ia], &shapes[*ib]);
            if intersection_test(&ga.placed(pa), ga.shape(), &gb.placed(pb), gb.shape())
                .unwrap_or(true)
            {
                pairs.push(((*ia).min(*ib), (*ia).max(*ib)));
            }
        }
    }
    pairs.sort_unstable();
}
