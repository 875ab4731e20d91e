//! Batched stepping (`BatchWorld::step`, auto-reset `same_step`, every core): the reference
//! generated world (4 UAVs, 10 targets, 20 fixed + 4 moving obstacles; sensing, beliefs,
//! collisions and discovery on) in N = 1, 64, 1024 copies, kinematic (eq. (2), one sub-step per
//! 0.1 s decision) and full dynamics (eq. (1) + controller at 500 Hz). Throughput is in
//! agent-steps (N · 4 per call); the actions are small seeded accelerations, fixed per run.
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rust_core::batch::{AutoresetMode, BatchOutputs, BatchWorld};
use rust_core::flight::DynamicsMode;

#[path = "support/reference.rs"]
mod reference;
use reference::{reference_scenario, small_accelerations};

fn bench_batch(c: &mut Criterion) {
    for (label, dynamics, sizes) in [
        ("kinematic", DynamicsMode::Kinematic, [1usize, 64, 1024]),
        ("full", DynamicsMode::Full, [1, 64, 1024]),
    ] {
        let mut group = c.benchmark_group(format!("batch {label}"));
        group.measurement_time(Duration::from_secs(4));
        group.sample_size(10);
        for n in sizes {
            let scenario = reference_scenario(dynamics).expect("the generator places all");
            let mut batch =
                BatchWorld::new(scenario, n, 1, AutoresetMode::SameStep, 0).expect("batch");
            let r = batch.num_agents();
            let actions = small_accelerations(&mut ChaCha8Rng::seed_from_u64(2), n * r);
            let mut outputs = BatchOutputs::for_batch(&batch);
            group.throughput(Throughput::Elements((n * r) as u64));
            group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| {
                    batch
                        .step(black_box(&actions), outputs.buffers())
                        .expect("valid actions");
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_batch);
criterion_main!(benches);
