//! APF planner costs: one decision of every UAV of a world with 4 UAVs, 10 targets and 20 fixed
//! (+ 4 moving) obstacles (divide by 4 for the cost per UAV), and one escape (roadmap build and
//! search) from a UAV's start towards a target.
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rust_core::planner::build_escape_roadmap;
use rust_core::policies::{ApfTeam, TeamPolicy};
use rust_core::scenario::{generate, GeneratorSpec};
use rust_core::world::World;
use std::hint::black_box;

fn bench_planner(c: &mut Criterion) {
    let scenario =
        generate(&GeneratorSpec::default()).expect("the default generator spec generates");
    let mut world = World::new(scenario).expect("a generated scenario builds a world");
    world.reset(0);
    let mut team = ApfTeam::new(world.num_uavs(), 0);
    let mut actions = vec![[0.0; 4]; world.num_uavs()];
    // Fly a little so that the UAVs are mid-task, not at rest on their start points.
    for _ in 0..20 {
        team.act(&world, &mut actions)
            .expect("the team acts in its own world");
        world.step(&actions).expect("the team's actions are valid");
    }
    c.bench_function("APF decision, 4 UAVs, 10 targets, 20+4 obstacles", |b| {
        b.iter(|| {
            team.act(black_box(&world), &mut actions)
                .expect("the team acts in its own world")
        })
    });

    let view = world.planning_view(0, None).expect("UAV 0 exists");
    let q = world.configuration(0).expect("UAV 0 exists");
    let target = world
        .target_pose(0)
        .expect("target 0 exists")
        .translation
        .vector;
    let goal = Vector3::new(target.x, target.y, q[2]);
    let params = world.scenario().planner.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    c.bench_function("escape roadmap (300 milestones) build + search", |b| {
        b.iter(|| build_escape_roadmap(&view, q, &goal, &params, 1.0, &mut rng))
    });
}

criterion_group!(benches, bench_planner);
criterion_main!(benches);
