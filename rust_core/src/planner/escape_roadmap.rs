use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::Vector3;
use rand::Rng;

use super::params::PlannerParams;
use super::path_shortcut::shortcut_path;
use super::planning_space::{position, PlanningSpace};

/// Neighbours each milestone tries to connect to (k-nearest PRM): keeps the number of
/// collision-checked edges linear in the number of milestones.
const NEIGHBOURS: usize = 12;

/// Draw attempts per requested milestone before the sampler gives up on a crowded subspace.
const ATTEMPTS_PER_MILESTONE: usize = 10;

/// The roadmap of one minimum-escaping episode (paper Sec. IV-A): milestones sampled in a random
/// subspace Q containing the UAV and part of a C-target region, collision-checked edges, and the
/// path to the reachable milestone nearest that region.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EscapeRoadmap {
    /// Corners (min, max) of the random subspace Q (m).
    pub subspace: (Vector3<f64>, Vector3<f64>),
    /// Milestone configurations; index 0 is the UAV's configuration when the escape started.
    pub milestones: Vec<[f64; 4]>,
    /// Potential at each milestone.
    pub potentials: Vec<f64>,
    /// Collision-free edges between milestones (indices).
    pub edges: Vec<(usize, usize)>,
    /// Waypoints from the start (excluded) to the chosen milestone, the roadmap's shortest path
    /// with its corners cut ([`shortcut_path`]); empty when no reachable milestone is nearer the
    /// C-target point than the start (by the waypoint tolerance).
    pub path: Vec<[f64; 4]>,
}

impl EscapeRoadmap {
    /// Snapshot validation: finite numbers, one potential per milestone, edges between
    /// milestones.
    pub(crate) fn check_restorable(&self) -> crate::Result<()> {
        let (low, high) = &self.subspace;
        let numbers = low.iter().chain(high.iter()).copied();
        let configurations = self.milestones.iter().chain(&self.path).flatten().copied();
        let numbers = numbers
            .chain(configurations)
            .chain(self.potentials.iter().copied());
        crate::snapshot::check_finite("escape roadmap", numbers)?;
        crate::snapshot::check_len(
            "roadmap potentials",
            self.potentials.len(),
            self.milestones.len(),
        )?;
        let n = self.milestones.len();
        if self.edges.iter().any(|&(a, b)| a >= n || b >= n) {
            return Err(crate::Error::Snapshot(
                "a roadmap edge names no milestone".into(),
            ));
        }
        Ok(())
    }
}

#[derive(PartialEq)]
struct Frontier {
    cost: f64,
    node: usize,
}

impl Eq for Frontier {}

impl Ord for Frontier {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then(other.node.cmp(&self.node))
    }
}

impl PartialOrd for Frontier {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Builds the escape roadmap from `start` towards the C-target region that contains
/// `c_target_point`, and searches it (Dijkstra on edge length) for the shortest path to the
/// reachable milestone nearest that point, then cuts the path's corners. `growth` (≥ 1) scales the subspace's margins: the
/// mode planner doubles it after every escape that did not lead to a measurement, so that a
/// passage far from the straight line (the wall of Sec. V-C) eventually falls inside Q.
pub fn build_escape_roadmap<S: PlanningSpace + ?Sized, R: Rng + ?Sized>(
    space: &S,
    start: [f64; 4],
    c_target_point: &Vector3<f64>,
    params: &PlannerParams,
    growth: f64,
    rng: &mut R,
) -> EscapeRoadmap {
    let here = position(&start);
    // A random subspace Q (Sec. IV-A): the box spanned by the UAV and the C-target point, grown
    // on each side by a random margin in [m, 3m] · growth.
    let scale = params.escape_margin * growth.max(1.0);
    let mut margin = || Vector3::from_fn(|_, _| scale * rng.random_range(1.0..=3.0));
    let lo = here.inf(c_target_point) - margin();
    let hi = here.sup(c_target_point) + margin();
    // Edges long enough to connect milestones at the subspace's mean spacing.
    let extent = hi - lo;
    let spacing = (extent.x * extent.y * extent.z / params.escape_milestones.max(2) as f64).cbrt();
    let connection_radius = params.escape_connection_radius.max(1.5 * spacing);

    let mut milestones = vec![start];
    let goal = [
        c_target_point.x,
        c_target_point.y,
        c_target_point.z,
        start[3],
    ];
    if space.is_free(c_target_point, params.escape_clearance) {
        milestones.push(goal);
    }
    let wanted = params.escape_milestones.max(2);
    let mut attempts = 0;
    while milestones.len() < wanted && attempts < wanted * ATTEMPTS_PER_MILESTONE {
        attempts += 1;
        let p = Vector3::from_fn(|i, _| rng.random_range(lo[i]..=hi[i]));
        if space.is_free(&p, params.escape_clearance) {
            milestones.push([p.x, p.y, p.z, start[3]]);
        }
    }
    let potentials: Vec<f64> = milestones.iter().map(|q| space.potential(q).0).collect();

    let points: Vec<Vector3<f64>> = milestones.iter().map(position).collect();
    let mut adjacency: Vec<Vec<(usize, f64)>> = vec![Vec::new(); points.len()];
    let mut edges = Vec::new();
    for i in 0..points.len() {
        let mut near: Vec<(f64, usize)> = (0..points.len())
            .filter(|&j| j != i)
            .map(|j| ((points[j] - points[i]).norm(), j))
            .filter(|&(d, _)| d <= connection_radius)
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(d, j) in near.iter().take(NEIGHBOURS) {
            let already = adjacency[i].iter().any(|&(k, _)| k == j);
            if !already && space.segment_is_free(&points[i], &points[j], params.escape_clearance) {
                adjacency[i].push((j, d));
                adjacency[j].push((i, d));
                edges.push((i.min(j), i.max(j)));
            }
        }
    }

    let mut distance = vec![f64::INFINITY; points.len()];
    let mut previous = vec![usize::MAX; points.len()];
    let mut heap = BinaryHeap::new();
    distance[0] = 0.0;
    heap.push(Frontier { cost: 0.0, node: 0 });
    while let Some(Frontier { cost, node }) = heap.pop() {
        if cost > distance[node] {
            continue;
        }
        for &(next, length) in &adjacency[node] {
            let candidate = cost + length;
            if candidate < distance[next] {
                distance[next] = candidate;
                previous[next] = node;
                heap.push(Frontier {
                    cost: candidate,
                    node: next,
                });
            }
        }
    }

    // The goal: the reachable milestone nearest the C-target point (itself a milestone when
    // free), so the path ends in the C-target region of the target that Q was built around. The
    // paper asks for "a milestone of lower potential", which that region guarantees only when
    // its well is the deepest around; with several targets almost in reach, the sum of their
    // wells can be deeper where the UAV already is, and only the region itself gets it out.
    let to_goal = |i: usize| (points[i] - c_target_point).norm();
    let best = (1..points.len())
        .filter(|&i| distance[i].is_finite())
        .filter(|&i| to_goal(i) + params.waypoint_tolerance < to_goal(0))
        .min_by(|&a, &b| {
            to_goal(a)
                .total_cmp(&to_goal(b))
                .then(potentials[a].total_cmp(&potentials[b]))
        });
    let mut path = Vec::new();
    if let Some(mut node) = best {
        while node != 0 {
            path.push(milestones[node]);
            node = previous[node];
        }
        path.reverse();
        path = shortcut_path(space, &start, &path, params.escape_clearance);
    }
    EscapeRoadmap {
        subspace: (lo, hi),
        milestones,
        potentials,
        edges,
        path,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::wall_space::WallSpace as Wall;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn finds_the_passage_and_every_edge_is_free() {
        let space = Wall {
            goal: Vector3::new(5.0, 0.0, 2.0),
        };
        let params = PlannerParams {
            escape_milestones: 300,
            escape_margin: 10.0,
            ..Default::default()
        };
        let start = [-3.0, 0.0, 2.0, 0.0];
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let map = build_escape_roadmap(&space, start, &space.goal, &params, 1.0, &mut rng);
        assert!(!map.path.is_empty());
        let end = map.path.last().unwrap();
        assert!(end[0] > 0.25, "ends behind the wall: {end:?}");
        let mut previous = position(&start);
        for waypoint in &map.path {
            let next = position(waypoint);
            assert!(space.segment_is_free(&previous, &next, params.escape_clearance));
            previous = next;
        }
        for &(a, b) in &map.edges {
            let (pa, pb) = (position(&map.milestones[a]), position(&map.milestones[b]));
            assert!(space.segment_is_free(&pa, &pb, params.escape_clearance));
        }
    }

    #[test]
    fn never_crosses_the_wall_when_q_misses_the_passage() {
        // Q spans |y| <= 1.5 at most: the passage (6 <= y <= 8) is outside it.
        let space = Wall {
            goal: Vector3::new(5.0, 0.0, 2.0),
        };
        let params = PlannerParams {
            escape_milestones: 150,
            escape_margin: 0.5,
            ..Default::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let map = build_escape_roadmap(
            &space,
            [-4.0, 0.0, 2.0, 0.0],
            &space.goal,
            &params,
            1.0,
            &mut rng,
        );
        assert!(map.subspace.1.y < 6.0);
        assert!(map.path.iter().all(|w| w[0] < 0.0), "{:?}", map.path);
    }
}
