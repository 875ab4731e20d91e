//! The grid baselines' parts against independent references: brute-force routing, the
//! closed-form 26-neighbour grid metric, analytic point-to-box distances.
use parry3d_f64::na::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rust_core::interrupt::Poll;
use rust_core::policies::grid::*;
use rust_core::policies::*;
use rust_core::scenario::Scenario;
use rust_core::world::World;

/// A 40 × 40 × 20 m world with one wall (x in [19.5, 20.5], y in [0, 30], full height).
fn walled_world() -> World {
    let text = r#"
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
[[uavs]]
position = [10.0, 10.0, 8.0]
[[targets]]
position = [30.0, 10.0, 0.5]
[[obstacles]]
position = [20.0, 15.0, 10.0]
shape = { kind = "cuboid", half_extents = [0.5, 15.0, 10.0] }
"#;
    World::new(Scenario::from_toml(text).expect("valid")).expect("world")
}

/// Distance from `p` to the wall box of [`walled_world`].
fn wall_distance(p: &Point3<f64>) -> f64 {
    let (lo, hi) = ([19.5, 0.0, 0.0], [20.5, 30.0, 20.0]);
    let d: Vec<f64> = (0..3)
        .map(|k| (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0))
        .collect();
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

#[test]
fn every_point_of_a_free_cell_keeps_the_clearance_from_the_wall_and_faces() {
    let world = walled_world();
    let params = BaselineParams::default();
    let grid = OccupancyGrid::new(&world, &params, |_| true, &mut Poll::never()).expect("grid");
    let body = world.body(0).unwrap().ball_radius().unwrap();
    let keep = body + params.clearance;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let half = 0.5 * params.cell_size;
    let (mut free, mut blocked_near) = (0, 0);
    for cell in 0..grid.num_cells() {
        let c = grid.center(cell);
        if !grid.is_free(cell) {
            blocked_near += usize::from(wall_distance(&c) < 3.0);
            continue;
        }
        free += 1;
        for _ in 0..4 {
            let p = c + parry3d_f64::na::Vector3::from_fn(|_, _| rng.random_range(-half..half));
            assert!(wall_distance(&p) >= keep, "cell {cell} point {p}");
            assert!((0..3).all(|k| p[k] - keep >= 0.0 && p[k] + keep <= [40.0, 40.0, 20.0][k]));
        }
    }
    // Not vacuous: most of the world is free (the faces and the wall take about half) and
    // cells near the wall are blocked.
    assert!(free > grid.num_cells() / 4 && blocked_near > 0);
}

#[test]
fn free_moves_never_cut_the_wall_corner() {
    let world = walled_world();
    let params = BaselineParams::default();
    let grid = OccupancyGrid::new(&world, &params, |_| true, &mut Poll::never()).expect("grid");
    let keep = world.body(0).unwrap().ball_radius().unwrap() + params.clearance;
    let mut moves = Vec::new();
    let mut checked = 0;
    for cell in (0..grid.num_cells()).filter(|&c| grid.is_free(c)) {
        let a = grid.center(cell);
        if wall_distance(&a) > 4.0 {
            continue;
        }
        grid.free_moves(cell, &mut moves);
        for &(next, _) in &moves {
            let b = grid.center(next);
            for s in 0..=20 {
                let p = a + (b - a) * (s as f64 / 20.0);
                assert!(wall_distance(&p) >= keep, "{a} -> {b} at {p}");
            }
            checked += 1;
        }
    }
    assert!(checked > 100);
}

/// The length of the shortest 26-neighbour path between cells `d` apart on an empty grid:
/// with the offsets sorted a ≥ b ≥ c, (a − b) axis steps, (b − c) face diagonals and c cube
/// diagonals.
fn octile(d: [i64; 3], cell: f64) -> f64 {
    let mut v = d.map(i64::abs);
    v.sort_unstable_by(|x, y| y.cmp(x));
    let [a, b, c] = v.map(|x| x as f64);
    cell * ((a - b) + (b - c) * 2f64.sqrt() + c * 3f64.sqrt())
}

#[test]
fn distance_field_is_the_grid_metric_in_free_space_and_detours_round_the_wall() {
    let world = walled_world();
    let params = BaselineParams::default();
    let s = params.cell_size;
    let open = OccupancyGrid::new(&world, &params, |_| false, &mut Poll::never())
        .expect("grid without the wall");
    let source = open.cell_of(&Point3::new(10.0, 20.0, 8.0)).unwrap();
    let field = DistanceField::new(&open, &[source], &mut Poll::never()).expect("field");
    let src = open.center(source);
    for p in [[30.0, 20.0, 8.0], [14.0, 33.0, 4.0], [25.0, 5.0, 12.0]] {
        let cell = open.cell_of(&Point3::from(p)).unwrap();
        let c = open.center(cell);
        let d = [0, 1, 2].map(|k| ((c[k] - src[k]) / s).round() as i64);
        assert!((field.at(cell) - octile(d, s)).abs() < 1e-3, "{p:?}");
    }
    // Through the wall's gap above y = 30: at least the detour via its end.
    let walled = OccupancyGrid::new(&world, &params, |_| true, &mut Poll::never()).expect("grid");
    let from = walled.cell_of(&Point3::new(10.0, 10.0, 8.0)).unwrap();
    let to = walled.cell_of(&Point3::new(30.0, 10.0, 8.0)).unwrap();
    let field = DistanceField::new(&walled, &[from], &mut Poll::never()).expect("field");
    let (a, b) = (walled.center(from), walled.center(to));
    let end = Point3::new(20.0, 30.0, 8.0);
    assert!(field.at(to) >= (end - a).norm() + (b - end).norm());
    assert!(field.at(to).is_finite());
    // Descending the field from `to` arrives at `from` through free cells.
    let mut moves = Vec::new();
    let (mut at, mut hops) = (to, 0);
    while let Some(next) = field.next_cell(&walled, at, &mut moves) {
        assert!(walled.is_free(next));
        at = next;
        hops += 1;
        assert!(hops < 1000);
    }
    assert_eq!(at, from);
}

/// The cheapest routes by enumeration: every assignment of the visitable targets to UAVs in
/// every order.
fn brute_force(problem: &RouteProblem) -> f64 {
    let (r, n) = (problem.value.len(), problem.value[0].len());
    fn permutations(items: &[usize]) -> Vec<Vec<usize>> {
        if items.is_empty() {
            return vec![vec![]];
        }
        let mut out = Vec::new();
        for i in 0..items.len() {
            let mut rest = items.to_vec();
            let first = rest.remove(i);
            for mut p in permutations(&rest) {
                p.insert(0, first);
                out.push(p);
            }
        }
        out
    }
    let mut best = f64::INFINITY;
    for assignment in 0..r.pow(n as u32) {
        let owner: Vec<usize> = (0..n).map(|t| assignment / r.pow(t as u32) % r).collect();
        let mut total = 0.0;
        for u in 0..r {
            let mine: Vec<usize> = (0..n).filter(|&t| owner[t] == u).collect();
            let cheapest = permutations(&mine)
                .iter()
                .map(|p| problem.route_cost(u, p))
                .fold(f64::INFINITY, f64::min);
            total += cheapest;
        }
        best = best.min(total);
    }
    best
}

#[test]
fn route_search_finds_the_brute_force_optimum_on_small_instances() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for case in 0..30 {
        let (r, n) = (1 + case % 2, 3 + case % 4);
        let points: Vec<[f64; 2]> = (0..n)
            .map(|_| [rng.random_range(0.0..50.0), rng.random_range(0.0..50.0)])
            .collect();
        let starts: Vec<[f64; 2]> = (0..r)
            .map(|_| [rng.random_range(0.0..50.0), rng.random_range(0.0..50.0)])
            .collect();
        let dist =
            |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        let problem = RouteProblem {
            value: (0..r)
                .map(|_| (0..n).map(|_| rng.random_range(0.5..5.0)).collect())
                .collect(),
            start: starts
                .iter()
                .map(|&s| points.iter().map(|&p| dist(s, p)).collect())
                .collect(),
            between: (0..r)
                .map(|_| {
                    points
                        .iter()
                        .map(|&a| points.iter().map(|&b| dist(a, b)).collect())
                        .collect()
                })
                .collect(),
            horizon: 100.0,
        };
        let routes = problem
            .solve(16, &mut rng, &mut Poll::never())
            .expect("solved");
        let mut visited: Vec<usize> = routes.iter().flatten().copied().collect();
        visited.sort_unstable();
        assert_eq!(
            visited,
            (0..n).collect::<Vec<_>>(),
            "case {case}: each target once"
        );
        let optimum = brute_force(&problem);
        assert!(
            (problem.cost(&routes) - optimum).abs() <= 1e-9 * optimum.max(1.0),
            "case {case}"
        );
    }
}

#[test]
fn unreachable_or_worthless_targets_are_left_out_of_the_routes() {
    let problem = RouteProblem {
        value: vec![vec![1.0, 0.0, 2.0]],
        start: vec![vec![5.0, 1.0, f64::INFINITY]],
        between: vec![vec![vec![0.0; 3]; 3]],
        horizon: 100.0,
    };
    let routes = problem
        .solve(4, &mut ChaCha8Rng::seed_from_u64(0), &mut Poll::never())
        .expect("solved");
    assert_eq!(routes, vec![vec![0]]);
}

#[test]
fn out_of_range_parameters_name_their_field() {
    for (params, field) in [
        (
            BaselineParams {
                cell_size: 0.0,
                ..Default::default()
            },
            "cell_size",
        ),
        (
            BaselineParams {
                clearance: f64::NAN,
                ..Default::default()
            },
            "clearance",
        ),
        (
            BaselineParams {
                restarts: 0,
                ..Default::default()
            },
            "restarts",
        ),
        (
            BaselineParams {
                hold_timeout: -1.0,
                ..Default::default()
            },
            "hold_timeout",
        ),
    ] {
        let message = params.validate().unwrap_err().to_string();
        assert!(message.starts_with(field), "{message}");
        assert!(InformativeGreedyTeam::new(1, params.clone()).is_err());
        assert!(PrivilegedRoutingTeam::new(1, 0, params).is_err());
    }
    let world = walled_world();
    let tiny = BaselineParams {
        cell_size: 0.01,
        ..Default::default()
    };
    let message = OccupancyGrid::new(&world, &tiny, |_| true, &mut Poll::never())
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("cell_size"), "{message}");
}

#[test]
fn a_target_goes_to_the_uav_that_gains_most_there() {
    // Two UAVs 10 m from each of two targets; UAV 0's sensor gains 3.6 bits at each, UAV 1's
    // 0.36 (a precise sensor before any wide reading). Whatever the order, the most information
    // within the horizon comes from UAV 0 taking both (3.6 · (90 + 80) > 3.6 · 90 + 0.36 · 90).
    let problem = RouteProblem {
        value: vec![vec![3.6, 3.6], vec![0.36, 0.36]],
        start: vec![vec![10.0, 10.0], vec![10.0, 10.0]],
        between: vec![vec![vec![0.0, 10.0], vec![10.0, 0.0]]; 2],
        horizon: 100.0,
    };
    let routes = problem
        .solve(4, &mut ChaCha8Rng::seed_from_u64(0), &mut Poll::never())
        .expect("solved");
    assert_eq!(routes[0].len(), 2, "{routes:?}");
    assert!(routes[1].is_empty(), "{routes:?}");
}

#[test]
fn measuring_cells_are_the_whole_fov_footprint() {
    // The default FOV is a downward cone (half-angle α = 0.5 rad, range 20 m) and the target a
    // ball (r = 0.5 m) at z = 0.5: from a cell centre at height z the centre of the target is
    // inside the cone within (z − 0.5)·tan α horizontally, and the ball touches it within
    // (z − 0.5)·tan α + r / cos α. With the ± 0.5 m tracking margin, every free cell with
    // horizontal distance + margin inside the first bound measures, and none beyond the second.
    let world = walled_world();
    let params = BaselineParams::default();
    let open = OccupancyGrid::new(&world, &params, |_| false, &mut Poll::never())
        .expect("grid without the wall");
    let mut fields = TargetFields::new(&world, open.clone());
    let goal = fields.goal(&world, 0, 0, &mut Poll::never()).expect("goal");
    let (alpha, r, margin) = (0.5f64, 0.5, TRACKING_MARGIN);
    let horizontal = |c: &Point3<f64>| ((c.x - 30.0).powi(2) + (c.y - 10.0).powi(2)).sqrt();
    let mut widest: f64 = 0.0;
    for cell in (0..open.num_cells()).filter(|&c| open.is_free(c)) {
        let c = open.center(cell);
        let (h, depth) = (horizontal(&c), c.z - 0.5);
        let inside = depth > 0.0 && depth < 19.0 && h + margin < depth * alpha.tan() - 1e-6;
        let touches = h - margin <= depth * alpha.tan() + r / alpha.cos() + 1e-6;
        let measuring = goal.cells.contains(&cell);
        assert!(
            !inside || measuring,
            "cell at {c} sees the target but is not measuring"
        );
        assert!(
            !measuring || touches,
            "cell at {c} is measuring but cannot see the target"
        );
        if measuring {
            widest = widest.max(h);
        }
    }
    // Out to the footprint's edge (about 6 m at the top of the free cells), not 2 m.
    assert!(widest > 5.0, "widest measuring cell {widest} m");
}
