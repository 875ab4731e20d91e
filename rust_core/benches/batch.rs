//! Batched stepping (`BatchWorld::step`, auto-reset `same_step`, every core): the reference
//! generated world (4 UAVs, 10 targets, 20 fixed + 4 moving obstacles; sensing, beliefs,
//! collisions and discovery on) in N = 1, 64, 1024 copies, kinematic (eq. (2), one sub-step per
//! 0.1 s decision) and full dynamics (eq. (1) + controller at 500 Hz). Throughput is in
//! agent-steps (N · 4 per call); the actions are small seeded accelerations, fixed per run.
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rust_core::batch::{AutoresetMode, BatchBuffers, BatchWorld};
use rust_core::flight::DynamicsMode;
use rust_core::scenario::{generate, GeneratorSpec, Scenario};

fn scenario(dynamics: DynamicsMode) -> Scenario {
    let mut scenario = generate(&GeneratorSpec::default()).expect("the generator places all");
    for uav in &mut scenario.uavs {
        uav.dynamics = dynamics;
    }
    if dynamics == DynamicsMode::Kinematic {
        scenario.physics_dt = scenario.decision_period;
    }
    scenario
}

fn bench_batch(c: &mut Criterion) {
    for (label, dynamics, sizes) in [
        ("kinematic", DynamicsMode::Kinematic, [1usize, 64, 1024]),
        ("full", DynamicsMode::Full, [1, 64, 1024]),
    ] {
        let mut group = c.benchmark_group(format!("batch {label}"));
        group.measurement_time(Duration::from_secs(4));
        group.sample_size(10);
        for n in sizes {
            let mut batch = BatchWorld::new(scenario(dynamics), n, 1, AutoresetMode::SameStep, 0)
                .expect("batch");
            let (r, size) = (batch.num_agents(), batch.observation_size());
            let mut rng = ChaCha8Rng::seed_from_u64(2);
            let actions: Vec<[f64; 4]> = (0..n * r)
                .map(|_| [(); 4].map(|_| rng.random_range(-0.05..0.05)))
                .collect();
            let mut observations = vec![0.0; n * r * size];
            let mut final_observations = vec![0.0; n * r * size];
            let mut rewards = vec![0.0; n * r];
            let mut terminated = vec![false; n * r];
            let mut active = vec![false; n * r];
            let (mut truncated, mut episode_over, mut reset) =
                (vec![false; n], vec![false; n], vec![false; n]);
            group.throughput(Throughput::Elements((n * r) as u64));
            group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| {
                    let out = BatchBuffers {
                        observations: &mut observations,
                        final_observations: &mut final_observations,
                        rewards: &mut rewards,
                        terminated: &mut terminated,
                        active: &mut active,
                        truncated: &mut truncated,
                        episode_over: &mut episode_over,
                        reset: &mut reset,
                    };
                    batch.step(black_box(&actions), out).expect("valid actions");
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_batch);
criterion_main!(benches);
