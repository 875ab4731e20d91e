use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::na::{Point3, Vector3};

use super::events::{Event, ObjectRef, StepOutcome};
use super::state::{obstacle_groups, World};
use crate::geometry::ObstacleSet;

/// Calls `found(local_index)` for every object of `set` (any placed set: targets or obstacles)
/// not yet `known` whose shape comes within `range` m of the point `at` (parry point
/// projection; 0 when the point is inside), in ascending index order.
pub(crate) fn discover(
    at: &Point3<f64>,
    range: f64,
    set: &ObstacleSet<'_>,
    known: impl Fn(usize) -> bool,
    scratch: &mut Vec<usize>,
    mut found: impl FnMut(usize),
) {
    let reach = Aabb::new(at - Vector3::repeat(range), at + Vector3::repeat(range));
    set.broad_phase.wide_overlaps_sorted(&reach, scratch);
    for &local in scratch.iter() {
        if known(local) {
            continue;
        }
        let shape = &set.shapes[local];
        if shape
            .shape()
            .distance_to_point(&shape.placed(&set.poses[local]), at, true)
            <= range
        {
            found(local);
        }
    }
}

impl World {
    /// Sub-step phase (4): discovery. Each live UAV discovers the objects within its detection
    /// range that it does not know of yet (in `central` mode: that the team does not know of).
    pub(super) fn discover_nearby(&mut self, substep: u32, outcome: &mut StepOutcome) {
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut found = Vec::new();
        for j in 0..self.uavs.len() {
            if !self.uavs[j].alive || !self.anything_unknown_to(j) {
                continue;
            }
            found.clear();
            self.objects_found_by(j, &mut scratch, &mut found);
            for &object in &found {
                self.take_discovery(j, object);
                outcome.events.push(Event::Discovery {
                    uav: j,
                    object,
                    substep,
                });
            }
        }
        self.scratch = scratch;
    }

    /// Whether some target or obstacle is unknown to UAV `uav`.
    fn anything_unknown_to(&self, uav: usize) -> bool {
        let own = self.knowledge.as_ref().and_then(|k| k.own[uav].as_deref());
        let (targets, obstacles) = match own {
            Some(own) => (&own.target_known, &own.obstacle_known),
            None => (&self.target_known, &self.obstacle_known),
        };
        targets.iter().chain(obstacles).any(|k| !k)
    }

    /// The objects UAV `uav` discovers where it is now: targets first, then the fixed and the
    /// moving obstacles, each in ascending index order.
    fn objects_found_by(&self, uav: usize, scratch: &mut Vec<usize>, found: &mut Vec<ObjectRef>) {
        let fixed = &*self.fixed;
        let [(static_set, _), (moving_set, _)] =
            obstacle_groups(fixed, &self.moving_poses, &self.moving_phase);
        let at = Point3::from(self.uavs[uav].pose.translation.vector);
        let range = self.scenario.uavs[uav].detection_range;
        let target_set = ObstacleSet {
            shapes: &fixed.compiled.target_shapes,
            poses: &fixed.target_poses,
            broad_phase: &fixed.target_phase,
        };
        discover(
            &at,
            range,
            &target_set,
            |t| self.knows_target(uav, t),
            scratch,
            |t| found.push(ObjectRef::Target(t)),
        );
        for (set, ids) in [
            (&static_set, &fixed.static_ids),
            (&moving_set, &fixed.moving_ids),
        ] {
            let first = found.len();
            discover(
                &at,
                range,
                set,
                |local| self.knows_obstacle(uav, ids[local]),
                scratch,
                |local| found.push(ObjectRef::Obstacle(ids[local])),
            );
            found[first..].sort_unstable_by_key(|o| match o {
                ObjectRef::Obstacle(i) | ObjectRef::Target(i) => *i,
            });
        }
    }
}
