//! The reference generated world of the speed benches and the `batch_steps` example (4 UAVs,
//! 10 targets, 20 fixed and 4 moving obstacles) in either flight model, and the small seeded
//! accelerations its UAVs hover with. Included by path, so every measure runs the same world.
use rand::Rng;
use rust_core::flight::DynamicsMode;
use rust_core::scenario::{generate, GeneratorSpec, Scenario};

/// The default generator's world with every UAV on `dynamics`; kinematic worlds take one
/// sub-step per decision (eq. (2) needs no finer step).
pub fn reference_scenario(dynamics: DynamicsMode) -> rust_core::Result<Scenario> {
    let mut scenario = generate(&GeneratorSpec::default())?;
    for uav in &mut scenario.uavs {
        uav.dynamics = dynamics;
    }
    if dynamics == DynamicsMode::Kinematic {
        scenario.physics_dt = scenario.decision_period;
    }
    Ok(scenario)
}

/// `count` normalised actions drawn uniformly from ±0.05 on every axis: the UAVs stay near their
/// start, so episodes run their full length and every UAV keeps sensing.
pub fn small_accelerations(rng: &mut impl Rng, count: usize) -> Vec<[f64; 4]> {
    (0..count)
        .map(|_| [(); 4].map(|_| rng.random_range(-0.05..0.05)))
        .collect()
}
