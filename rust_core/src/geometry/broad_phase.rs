use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};

/// A bounding-volume hierarchy (parry's `Bvh`) over the world boxes of a set of objects,
/// indexed `0..len`: the broad phase that keeps collision, sensing and line-of-sight checks
/// near-linear in the number of objects. Static sets are built once; moving ones are rebuilt
/// per physics sub-step with [`rebuild`](Self::rebuild) (O(n log n)).
#[derive(Clone, Default)]
pub struct BroadPhase {
    tree: Bvh,
    boxes: Vec<Aabb>,
}

impl std::fmt::Debug for BroadPhase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BroadPhase")
            .field("len", &self.boxes.len())
            .finish()
    }
}

impl BroadPhase {
    /// A hierarchy over `boxes` (object `i` has box `boxes[i]`).
    pub fn new(boxes: Vec<Aabb>) -> Self {
        let tree = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
        BroadPhase { tree, boxes }
    }

    /// Replaces the boxes (same or different count) and rebuilds the hierarchy.
    pub fn rebuild(&mut self, boxes: impl IntoIterator<Item = Aabb>) {
        self.boxes.clear();
        self.boxes.extend(boxes);
        self.tree = Bvh::from_leaves(BvhBuildStrategy::Binned, &self.boxes);
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// Whether there are no objects.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// The box of object `index`.
    pub fn aabb(&self, index: usize) -> &Aabb {
        &self.boxes[index]
    }

    /// Calls `visit` with the index of every object whose box intersects `query` (in no
    /// particular order; callers that need determinism must not depend on it).
    pub fn for_each_overlap(&self, query: &Aabb, mut visit: impl FnMut(usize)) {
        if self.boxes.is_empty() {
            return;
        }
        for leaf in self.tree.intersect_aabb(query) {
            // The tree's boxes may be slightly loosened; re-check the exact box.
            let index = leaf as usize;
            if self.boxes[index].intersects(query) {
                visit(index);
            }
        }
    }

    /// Indices of the objects whose box intersects `query`, sorted ascending (deterministic).
    pub fn overlaps_sorted(&self, query: &Aabb, out: &mut Vec<usize>) {
        out.clear();
        self.for_each_overlap(query, |i| out.push(i));
        out.sort_unstable();
    }

    /// The underlying parry tree (for ray casts).
    pub(crate) fn tree(&self) -> &Bvh {
        &self.tree
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::na::Point3;

    fn unit_box_at(x: f64) -> Aabb {
        Aabb::new(Point3::new(x, 0.0, 0.0), Point3::new(x + 1.0, 1.0, 1.0))
    }

    #[test]
    fn finds_exactly_the_overlapping_boxes() {
        let phase = BroadPhase::new((0..100).map(|i| unit_box_at(2.0 * i as f64)).collect());
        let mut hits = Vec::new();
        // [9.5, 14.5] overlaps the boxes starting at 8 ([8,9] no), 10, 12, 14.
        let query = Aabb::new(Point3::new(9.5, 0.5, 0.5), Point3::new(14.5, 0.6, 0.6));
        phase.overlaps_sorted(&query, &mut hits);
        assert_eq!(hits, vec![5, 6, 7]);
    }

    #[test]
    fn empty_phase_reports_nothing() {
        let phase = BroadPhase::new(Vec::new());
        let mut hits = vec![1];
        phase.overlaps_sorted(&unit_box_at(0.0), &mut hits);
        assert!(hits.is_empty());
    }
}
