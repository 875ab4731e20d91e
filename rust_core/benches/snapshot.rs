//! The cost of branching a world, as look-ahead planners (MCTS/POMCP-style) do: on the reference
//! world of `benches/world.rs` (4 UAVs, 10 targets, 20 + 4 obstacles, full dynamics) 20 decision
//! steps into an episode:
//! - `snapshot`: `World::snapshot` (scenario TOML + postcard episode state, checksummed);
//! - `restore`: `World::restore` of those bytes into a world of the same scenario (decode,
//!   validate, install; nothing rebuilt);
//! - `snapshot + restore`: one branch point through bytes;
//! - `clone`: `World::clone`, the in-process branch (shares the immutable parts);
//! - `decision step`: one step of the same world, the unit to compare the others with.
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rust_core::scenario::{generate, GeneratorSpec};
use rust_core::world::World;

fn reference_world() -> World {
    let mut scenario =
        generate(&GeneratorSpec::default()).expect("the generator places every object");
    scenario.max_steps = 0;
    let mut world = World::new(scenario).expect("generated scenarios validate");
    world.reset(3);
    let hold = vec![[0.0; 4]; world.num_uavs()];
    for _ in 0..20 {
        world.step(&hold).expect("valid actions");
    }
    world
}

fn bench_snapshot(c: &mut Criterion) {
    let world = reference_world();
    let bytes = world.snapshot().expect("snapshot");
    let mut target = world.clone();
    let mut group = c.benchmark_group("snapshot (reference world)");
    group.bench_function("snapshot", |b| {
        b.iter(|| black_box(world.snapshot().expect("a world snapshots")))
    });
    group.bench_function("restore", |b| {
        b.iter(|| {
            target
                .restore(black_box(&bytes))
                .expect("the world's own snapshot restores")
        })
    });
    group.bench_function("snapshot + restore", |b| {
        b.iter(|| {
            target
                .restore(&world.snapshot().expect("a world snapshots"))
                .expect("the world's own snapshot restores")
        })
    });
    group.bench_function("clone", |b| b.iter(|| black_box(world.clone())));
    let hold = vec![[0.0; 4]; world.num_uavs()];
    group.bench_function("decision step", |b| {
        b.iter_batched(
            || world.clone(),
            |mut w| black_box(w.step(&hold).expect("holding still is a valid action")),
            criterion::BatchSize::SmallInput,
        )
    });
    group.finish();
    println!("snapshot size: {} bytes", bytes.len());
}

criterion_group!(benches, bench_snapshot);
criterion_main!(benches);
