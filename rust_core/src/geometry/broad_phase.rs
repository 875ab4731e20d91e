use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::{Ray, RayCast};

/// A bounding-volume hierarchy (parry's `Bvh`) over the world boxes of a set of objects,
/// indexed `0..len`: the broad phase that keeps collision, sensing and line-of-sight checks
/// near-linear in the number of objects. Static sets are built once; moving ones are rebuilt
/// per physics sub-step with [`rebuild`](Self::rebuild) (O(n log n)). Sets of at most
/// [`LINEAR_LIMIT`](Self::LINEAR_LIMIT) objects build no tree and are scanned (cheaper than
/// building and walking a tree for a handful of boxes).
#[derive(Clone, Default)]
pub struct BroadPhase {
    tree: Bvh,
    boxes: Vec<Aabb>,
}

/// `a.intersects(b)` (the closed boxes overlap on every axis; false when a coordinate is NaN),
/// as six comparisons without early exits, so that a linear scan runs without branching per
/// axis.
fn boxes_overlap(a: &Aabb, b: &Aabb) -> bool {
    (a.mins.x <= b.maxs.x)
        & (a.mins.y <= b.maxs.y)
        & (a.mins.z <= b.maxs.z)
        & (a.maxs.x >= b.mins.x)
        & (a.maxs.y >= b.mins.y)
        & (a.maxs.z >= b.mins.z)
}

impl std::fmt::Debug for BroadPhase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BroadPhase")
            .field("len", &self.boxes.len())
            .finish()
    }
}

impl BroadPhase {
    /// Sets up to this size are scanned linearly instead of through a tree.
    pub const LINEAR_LIMIT: usize = 16;

    /// Sets up to this size are scanned by [`wide_overlaps_sorted`](Self::wide_overlaps_sorted)
    /// even when they have a tree.
    const WIDE_SCAN_LIMIT: usize = 32;

    fn tree_for(boxes: &[Aabb]) -> Bvh {
        if boxes.len() <= Self::LINEAR_LIMIT {
            Bvh::new()
        } else {
            Bvh::from_leaves(BvhBuildStrategy::Binned, boxes)
        }
    }

    /// A hierarchy over `boxes` (object `i` has box `boxes[i]`).
    pub fn new(boxes: Vec<Aabb>) -> Self {
        let tree = Self::tree_for(&boxes);
        BroadPhase { tree, boxes }
    }

    /// Replaces the boxes (same or different count) and rebuilds the hierarchy.
    pub fn rebuild(&mut self, boxes: impl IntoIterator<Item = Aabb>) {
        self.boxes.clear();
        self.boxes.extend(boxes);
        self.tree = Self::tree_for(&self.boxes);
    }

    fn is_linear(&self) -> bool {
        self.boxes.len() <= Self::LINEAR_LIMIT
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
        if self.is_linear() {
            for (index, aabb) in self.boxes.iter().enumerate() {
                if boxes_overlap(aabb, query) {
                    visit(index);
                }
            }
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

    /// [`overlaps_sorted`](Self::overlaps_sorted) (the same indices in the same order) for a
    /// query box that is large against the objects, such as a detection range: up to 32
    /// objects are scanned, since such a box meets most of a small tree (the `hot_paths`
    /// benchmark's "broad phase", 15 m queries over 20 boxes, takes 0.46× the walk's time with
    /// the boxes scanned). A small box, such as a UAV body's, is cheaper through the tree.
    pub(crate) fn wide_overlaps_sorted(&self, query: &Aabb, out: &mut Vec<usize>) {
        if self.boxes.len() > Self::WIDE_SCAN_LIMIT || self.is_linear() {
            return self.overlaps_sorted(query, out);
        }
        out.clear();
        for (index, aabb) in self.boxes.iter().enumerate() {
            if boxes_overlap(aabb, query) {
                out.push(index);
            }
        }
    }

    /// Whether any object's exact ray test `hit(index, max_toi)` (returning the time of impact)
    /// reports a hit before `max_toi` along `ray`: boxes the ray misses are skipped.
    pub fn any_ray_hit(
        &self,
        ray: &Ray,
        max_toi: f64,
        hit: impl Fn(usize, f64) -> Option<f64>,
    ) -> bool {
        if self.is_linear() {
            return self.boxes.iter().enumerate().any(|(index, aabb)| {
                aabb.cast_local_ray(ray, max_toi, true).is_some() && hit(index, max_toi).is_some()
            });
        }
        self.tree
            .cast_ray(ray, max_toi, |leaf, best| hit(leaf as usize, best))
            .is_some()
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
    fn small_sets_scan_and_agree_with_the_tree() {
        let query = Aabb::new(Point3::new(3.5, 0.5, 0.5), Point3::new(6.5, 0.6, 0.6));
        let mut small_hits = Vec::new();
        BroadPhase::new((0..10).map(|i| unit_box_at(i as f64)).collect())
            .overlaps_sorted(&query, &mut small_hits);
        assert_eq!(small_hits, vec![3, 4, 5, 6]);
        let ray = Ray::new(Point3::new(-1.0, 0.5, 0.5), parry3d_f64::na::Vector3::x());
        for n in [5usize, 50] {
            let phase = BroadPhase::new((0..n).map(|i| unit_box_at(2.0 * i as f64)).collect());
            // A ray along x at y = z = 0.5 meets box 0 at x = 0 (toi 1); stopping at toi 0.5 it does not.
            assert!(phase.any_ray_hit(&ray, 2.0, |i, max| phase
                .aabb(i)
                .cast_local_ray(&ray, max, true)));
            assert!(!phase.any_ray_hit(&ray, 0.5, |i, max| phase
                .aabb(i)
                .cast_local_ray(&ray, max, true)));
        }
    }

    proptest::proptest! {
        /// Scanned (up to `LINEAR_LIMIT` boxes, or `WIDE_SCAN_LIMIT` for a wide query) or walked
        /// through the tree (more), the overlaps are exactly the boxes parry's
        /// `Aabb::intersects` says meet the query, in order.
        #[test]
        fn overlaps_are_parrys_intersections(
            corners in proptest::collection::vec(
                (proptest::array::uniform3(-10.0..10.0f64), proptest::array::uniform3(0.0..4.0f64)),
                1..60,
            ),
            low in proptest::array::uniform3(-12.0..12.0f64),
            size in proptest::array::uniform3(0.0..6.0f64),
        ) {
            let boxes: Vec<Aabb> = corners
                .iter()
                .map(|(c, s)| Aabb::new(Point3::from(*c), Point3::new(c[0] + s[0], c[1] + s[1], c[2] + s[2])))
                .collect();
            let query = Aabb::new(
                Point3::from(low),
                Point3::new(low[0] + size[0], low[1] + size[1], low[2] + size[2]),
            );
            let expected: Vec<usize> = (0..boxes.len()).filter(|&i| boxes[i].intersects(&query)).collect();
            let mut hits = Vec::new();
            let phase = BroadPhase::new(boxes.clone());
            phase.overlaps_sorted(&query, &mut hits);
            proptest::prop_assert_eq!(&hits, &expected);
            phase.wide_overlaps_sorted(&query, &mut hits);
            proptest::prop_assert_eq!(&hits, &expected);
            for b in &boxes {
                proptest::prop_assert_eq!(boxes_overlap(b, &query), b.intersects(&query));
            }
        }
    }

    #[test]
    fn a_nan_box_overlaps_nothing_as_in_parry() {
        let query = unit_box_at(0.0);
        let mut nan = unit_box_at(0.0);
        nan.mins.y = f64::NAN;
        assert_eq!(boxes_overlap(&nan, &query), nan.intersects(&query));
        assert!(!boxes_overlap(&nan, &query));
    }

    #[test]
    fn empty_phase_reports_nothing() {
        let phase = BroadPhase::new(Vec::new());
        let mut hits = vec![1];
        phase.overlaps_sorted(&unit_box_at(0.0), &mut hits);
        assert!(hits.is_empty());
    }
}
