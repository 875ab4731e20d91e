//! Flight-engine costs per vehicle at the default physics rate (200 Hz):
//! - one physics sub-step, full model (smoother + geometric controller + eq. (1) RK4) and
//!   kinematic model (eq. (2));
//! - one simulated UAV-second of the full model while it flies a 1 m step, at the default rate
//!   (200 sub-steps) and at 500 Hz (500), whose time gives "simulated UAV-seconds per
//!   wall-clock second on one core" = 1 s / time.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rust_core::flight::{
    AirframeParams, Command, CommandLimits, DynamicsMode, Vehicle, DEFAULT_PHYSICS_DT,
};
use std::hint::black_box;

fn flying(mode: DynamicsMode) -> Vehicle {
    flying_at(mode, DEFAULT_PHYSICS_DT)
}

fn flying_at(mode: DynamicsMode, physics_dt: f64) -> Vehicle {
    let mut v = Vehicle::new(
        AirframeParams::default(),
        CommandLimits::default(),
        mode,
        physics_dt,
    )
    .expect("the bench airframe and limits are valid");
    v.reset(Vector3::new(0.0, 0.0, 1.0), 0.0);
    v.set_command(Command::Velocity {
        velocity: Vector3::new(1.0, 0.5, 0.0),
        yaw_rate: 0.2,
    })
    .expect("a finite velocity command");
    v
}

fn bench_flight(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for (name, mode) in [
        (
            "substep full (smoother+controller+eq.1)",
            DynamicsMode::Full,
        ),
        ("substep kinematic (eq.2)", DynamicsMode::Kinematic),
    ] {
        let mut vehicle = flying(mode);
        c.bench_function(name, |b| {
            b.iter(|| {
                vehicle.substep(&mut rng);
                black_box(vehicle.state().position)
            })
        });
    }

    for (label, physics_dt) in [("the default rate", DEFAULT_PHYSICS_DT), ("500 Hz", 0.002)] {
        let per_second = (1.0 / physics_dt).round() as usize;
        let mut group = c.benchmark_group(format!("simulated UAV-second, full model at {label}"));
        group.throughput(Throughput::Elements(1));
        group.bench_function("1 UAV-s", |b| {
            b.iter_batched_ref(
                || {
                    let mut v = flying_at(DynamicsMode::Full, physics_dt);
                    v.set_command(Command::Waypoint {
                        offset: Vector3::new(1.0, 0.0, 0.0),
                        yaw_offset: 0.5,
                    })
                    .expect("a finite waypoint command");
                    v
                },
                |v| {
                    for _ in 0..per_second {
                        v.substep(&mut rng);
                    }
                    black_box(v.state().position)
                },
                criterion::BatchSize::SmallInput,
            )
        });
        group.finish();
    }
}

criterion_group!(benches, bench_flight);
criterion_main!(benches);
