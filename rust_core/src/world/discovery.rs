use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::na::{Point3, Vector3};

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
    set.broad_phase.overlaps_sorted(&reach, scratch);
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
