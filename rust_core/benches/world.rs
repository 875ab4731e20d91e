//! World step costs (one decision step = 0.1 s simulated = 20 physics sub-steps at the default
//! 200 Hz):
//! - the reference world: 4 UAVs, 10 targets, 20 fixed + 4 moving obstacles, full dynamics
//!   (smoother + geometric controller + eq. (1)), sensing, collisions and discovery on. Its time
//!   per step gives "simulated UAV-seconds per wall-clock second" = 4 · 0.1 s / time;
//! - scaling with the number of UAVs (1 → 64), targets (10 → 1000) and fixed obstacles
//!   (10 → 1000), the other counts held at the reference values.
//!
//! Worlds come from the procedural generator (fixed seed); the UAVs hold position with small
//! seeded random accelerations, and a world is reset when its episode ends or a UAV is down.
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rust_core::scenario::{generate, GeneratorSpec};
use rust_core::world::World;

fn world(spec: GeneratorSpec) -> World {
    let mut scenario = generate(&spec).expect("the generator places every object");
    scenario.max_steps = 0;
    World::new(scenario).expect("generated scenarios validate")
}

/// Workspace side (m) giving `obstacles` fixed obstacles about the reference density
/// (20 per 100 m × 100 m), never below 100 m.
fn side_for(obstacles: usize) -> f64 {
    (100.0 * (obstacles as f64 / 20.0).sqrt()).max(100.0)
}

fn step_once(world: &mut World, rng: &mut ChaCha8Rng, actions: &mut Vec<[f64; 4]>) {
    // Keep every UAV flying (a moving obstacle may hit one): the scaling figures are then per
    // live UAV. The reset is cheap next to a step and amortised over the episode.
    if world.is_done() || world.alive().contains(&false) {
        world.reset(rng.random());
    }
    actions.clear();
    actions.extend((0..world.num_uavs()).map(|_| [(); 4].map(|_| rng.random_range(-0.05..0.05))));
    black_box(world.step(actions).expect("valid actions"));
}

fn bench_reference(c: &mut Criterion) {
    let mut group = c.benchmark_group("world");
    group.throughput(Throughput::Elements(4));
    let mut w = world(GeneratorSpec::default());
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut actions = Vec::new();
    group.bench_function(
        "decision step: 4 UAVs, 10 targets, 20+4 obstacles, full",
        |b| b.iter(|| step_once(&mut w, &mut rng, &mut actions)),
    );
    group.finish();
}

fn bench_scaling(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut actions = Vec::new();
    let mut group = c.benchmark_group("world scaling: uavs");
    for uavs in [1usize, 4, 16, 64] {
        let mut w = world(GeneratorSpec {
            num_uavs: uavs,
            ..GeneratorSpec::default()
        });
        group.throughput(Throughput::Elements(uavs as u64));
        group.bench_with_input(BenchmarkId::from_parameter(uavs), &uavs, |b, _| {
            b.iter(|| step_once(&mut w, &mut rng, &mut actions))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("world scaling: targets");
    for targets in [10usize, 100, 1000] {
        let side = side_for(targets / 5);
        let mut w = world(GeneratorSpec {
            num_targets: targets,
            workspace_size: [side, side, 30.0],
            ..GeneratorSpec::default()
        });
        group.bench_with_input(BenchmarkId::from_parameter(targets), &targets, |b, _| {
            b.iter(|| step_once(&mut w, &mut rng, &mut actions))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("world scaling: obstacles");
    for obstacles in [10usize, 100, 1000] {
        let side = side_for(obstacles);
        let mut w = world(GeneratorSpec {
            num_static_obstacles: obstacles,
            workspace_size: [side, side, 30.0],
            ..GeneratorSpec::default()
        });
        group.bench_with_input(
            BenchmarkId::from_parameter(obstacles),
            &obstacles,
            |b, _| b.iter(|| step_once(&mut w, &mut rng, &mut actions)),
        );
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_reference, bench_scaling
}
criterion_main!(benches);
