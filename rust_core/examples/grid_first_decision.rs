//! The first decision of the grid baselines on a 3.6 M-cell grid, split into phases: the
//! occupancy grid, one distance field over it, and the whole decision of each baseline with its
//! planning work (counted by the interrupt poll: one unit per grid cell tested or settled, per
//! measuring cell tested, per route-search trial). Times are wall clock on this machine; compare
//! them as ratios within one run.
//!
//!     cargo run --release -p rust_core --example grid_first_decision
use std::time::Instant;

use rust_core::interrupt::{Poll, WORK_PER_POLL};
use rust_core::policies::grid::{DistanceField, OccupancyGrid};
use rust_core::policies::{
    BaselineParams, InformativeGreedyTeam, PrivilegedRoutingTeam, TeamPolicy,
};
use rust_core::scenario::{generate, GeneratorSpec};
use rust_core::world::World;

fn main() {
    let scenario = generate(&GeneratorSpec {
        num_uavs: 16,
        num_targets: 256,
        workspace_size: [300.0, 300.0, 40.0],
        seed: 5,
        ..GeneratorSpec::default()
    })
    .expect("generated");
    let mut world = World::new(scenario).expect("valid");
    world.reset(0);
    let params = BaselineParams {
        cell_size: 1.0,
        ..BaselineParams::default()
    };
    let mut never = || false;
    let start = Instant::now();
    let known = |o| world.obstacle_known(o).unwrap_or(false);
    let grid = OccupancyGrid::new(&world, &params, known, &mut Poll::new(&mut never))
        .expect("the hook never interrupts");
    let grid_s = start.elapsed().as_secs_f64();
    println!(
        "occupancy grid: {} cells ({:?}), {} obstacles: {grid_s:.2} s",
        grid.num_cells(),
        grid.dims(),
        grid.num_included()
    );
    let q = world.configuration(0).expect("UAV 0 exists");
    let source = grid
        .cell_of(&[q[0], q[1], q[2]].into())
        .expect("uav_0 is inside");
    let start = Instant::now();
    DistanceField::new(&grid, &[source], &mut Poll::new(&mut never))
        .expect("the hook never interrupts");
    let field_s = start.elapsed().as_secs_f64();
    println!("one distance field from one cell over the whole grid: {field_s:.2} s");
    let r = world.num_uavs();
    let decide =
        |name: &str, team: &mut dyn FnMut(&mut dyn FnMut() -> bool) -> rust_core::Result<()>| {
            let mut polls = 0u64;
            let mut count = || {
                polls += 1;
                false
            };
            let start = Instant::now();
            team(&mut count).expect("the counting hook never interrupts");
            let s = start.elapsed().as_secs_f64();
            let work = polls as f64 * WORK_PER_POLL as f64;
            println!(
            "{name} first decision: {s:.1} s, {work:.3e} work units ({:.1} grids' worth of cells), \
             {:.1}x the grid build, {:.1}x one field",
            work / grid.num_cells() as f64,
            s / grid_s,
            s / field_s
        );
        };
    let mut actions = vec![[0.0; 4]; r];
    let mut greedy =
        InformativeGreedyTeam::new(r, params.clone()).expect("the default parameters are valid");
    decide("informative greedy", &mut |hook| {
        greedy.act_interruptible(&world, &mut actions, hook)
    });
    let mut oracle =
        PrivilegedRoutingTeam::new(r, 0, params.clone()).expect("the default parameters are valid");
    decide("privileged routing", &mut |hook| {
        oracle.act_interruptible(&world, &mut actions, hook)
    });
}
