//! The kernels a batched agent-step spends its time in (`benchmarks/profile_step.py` names
//! them), each alone, so that a regression in one shows here before it is lost in a step:
//! - observation building: one world's agent observations (`write_agent_observations`), the
//!   reference world (4 UAVs, 10 targets, 20 fixed + 4 moving obstacles);
//! - the FOV distance ρ: the downward cone's closed form (one UAV, one target);
//! - an obstacle vector / collision test: a body ball's separation from a box obstacle (one
//!   parry point projection);
//! - the broad phase: one UAV's detection-range query over the 20 fixed obstacles' boxes;
//! - one decision step of the kinematic reference world (eq. (2), one sub-step: motion,
//!   collisions, sensing, beliefs, discovery, episode end), observations not included.
//!
//! The flight model's sub-steps are in `benches/flight.rs`, the Bayes update and information
//! values in `benches/information.rs`.
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rust_core::flight::DynamicsMode;
use rust_core::geometry::{
    separation, Aabb, BroadPhase, DownwardCone, Geometry, Isometry3, Point3, Vector3,
};
use rust_core::observation::{agent_layout, write_agent_observations, ObservationScratch};
use rust_core::world::World;

#[path = "support/reference.rs"]
mod reference;
use reference::{reference_scenario, small_accelerations};

fn reference_world(dynamics: DynamicsMode) -> World {
    let mut scenario = reference_scenario(dynamics).expect("the generator places all");
    scenario.max_steps = 0;
    let mut world = World::new(scenario).expect("generated scenarios validate");
    world.reset(1);
    world
}

fn bench_observation(c: &mut Criterion) {
    let world = reference_world(DynamicsMode::Kinematic);
    let size = agent_layout(world.scenario()).size();
    let mut out = vec![0.0_f32; world.num_uavs() * size];
    let mut scratch = ObservationScratch::default();
    let mut group = c.benchmark_group("hot paths");
    group.throughput(Throughput::Elements(world.num_uavs() as u64));
    group.bench_function("observations of one world (4 agents)", |b| {
        b.iter(|| {
            write_agent_observations(black_box(&world), &mut scratch, &mut out).expect("observes")
        })
    });
    group.finish();
}

fn bench_geometry(c: &mut Criterion) {
    let mut group = c.benchmark_group("hot paths");
    let cone = DownwardCone {
        tan_half_angle: 0.6_f64.tan(),
        range: 30.0,
    };
    let apex = Point3::new(10.0, 20.0, 15.0);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let points: Vec<Point3<f64>> = (0..64)
        .map(|_| {
            Point3::new(
                rng.random_range(0.0..100.0),
                rng.random_range(0.0..100.0),
                0.5,
            )
        })
        .collect();
    group.throughput(Throughput::Elements(points.len() as u64));
    group.bench_function("FOV distance, cone closed form (per target)", |b| {
        b.iter(|| {
            points
                .iter()
                .map(|p| cone.distance(black_box(&apex), p))
                .sum::<f64>()
        })
    });

    let body = Geometry::ball(0.3, Vector3::zeros()).expect("a ball");
    let wall = Geometry::cuboid(Vector3::new(2.0, 5.0, 10.0), Vector3::zeros()).expect("a box");
    let wall_at = Isometry3::translation(40.0, 50.0, 10.0);
    let bodies: Vec<Isometry3<f64>> = points
        .iter()
        .map(|p| Isometry3::translation(p.x, p.y, 8.0))
        .collect();
    group.bench_function("body ball to box separation (per obstacle)", |b| {
        b.iter(|| {
            bodies
                .iter()
                .map(|at| {
                    separation(&body, black_box(at), &wall, &wall_at, 30.0)
                        .map_or(0.0, |s| s.distance)
                })
                .sum::<f64>()
        })
    });

    let boxes: Vec<Aabb> = (0..20)
        .map(|_| {
            let centre = Point3::new(
                rng.random_range(0.0..100.0),
                rng.random_range(0.0..100.0),
                10.0,
            );
            Aabb::new(
                centre - Vector3::new(3.0, 3.0, 10.0),
                centre + Vector3::new(3.0, 3.0, 10.0),
            )
        })
        .collect();
    let broad = BroadPhase::new(boxes);
    let queries: Vec<Aabb> = points
        .iter()
        .map(|p| {
            Aabb::new(
                p - Vector3::new(15.0, 15.0, 15.0),
                p + Vector3::new(15.0, 15.0, 15.0),
            )
        })
        .collect();
    let mut hits = Vec::new();
    group.bench_function("broad phase, 20 obstacles (per query)", |b| {
        b.iter(|| {
            let mut found = 0;
            for query in &queries {
                broad.overlaps_sorted(black_box(query), &mut hits);
                found += hits.len();
            }
            found
        })
    });
    group.finish();
}

fn bench_kinematic_step(c: &mut Criterion) {
    let mut world = reference_world(DynamicsMode::Kinematic);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut group = c.benchmark_group("hot paths");
    group.throughput(Throughput::Elements(world.num_uavs() as u64));
    group.bench_function("kinematic world step, no observations (4 agents)", |b| {
        b.iter(|| {
            if world.is_done() || world.alive().contains(&false) {
                world.reset(rng.random());
            }
            let actions = small_accelerations(&mut rng, world.num_uavs());
            black_box(world.step(&actions).expect("valid actions"))
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_observation,
    bench_geometry,
    bench_kinematic_step
);
criterion_main!(benches);
