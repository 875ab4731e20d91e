//! Construction, action checks, episode ends, seeding and determinism, moving obstacles.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

#[test]
fn paper_single_starts_with_80_bits_and_no_measurement() {
    let world = World::new(Scenario::builtin("paper_single").unwrap()).unwrap();
    assert!((world.total_entropy() - 80.0).abs() < 1e-9);
    assert_eq!(world.measurements(), 0);
    assert_eq!(world.num_targets(), 10);
}

#[test]
fn bad_actions_name_the_agent_and_index() {
    let text = hover_scenario("")
        + &uav_block([10.0, 10.0, 10.0], "")
        + &uav_block([20.0, 10.0, 10.0], "");
    let mut world = world_from(&text);
    let err = world
        .step(&[[0.0; 4], [0.0, 0.0, f64::NAN, 0.0]])
        .unwrap_err();
    assert_eq!(
        err,
        rust_core::Error::InvalidAction {
            agent: "uav_1".into(),
            message: "action[2] is not finite (NaN)".into()
        }
    );
    let err = world.step(&[[0.0; 4]]).unwrap_err();
    assert!(matches!(err, rust_core::Error::InvalidAction { ref agent, .. } if agent == "actions"));
    // Nothing moved.
    assert_eq!(world.steps(), 0);
}

#[test]
fn the_step_limit_truncates_and_further_steps_are_refused() {
    let text = hover_scenario("max_steps = 2")
        + &uav_block([10.0, 10.0, 10.0], "")
        + "[[targets]]\nposition = [30.0, 30.0, 0.5]\n";
    let mut world = world_from(&text);
    assert!(!world.step(&hold(&world)).unwrap().truncated);
    assert!(world.step(&hold(&world)).unwrap().truncated);
    assert!(matches!(
        world.step(&hold(&world)),
        Err(rust_core::Error::InvalidState(_))
    ));
    world.reset(1);
    assert!(world.step(&hold(&world)).is_ok());
}

/// Runs `steps` decision steps with seeded random actions; returns everything observable.
fn episode(
    world: &mut World,
    seed: u64,
    steps: usize,
) -> (Vec<i64>, Vec<StepOutcome>, Vec<[f64; 4]>) {
    world.reset(seed);
    let classes = (0..world.num_targets())
        .map(|t| world.true_class(t).expect("the test's inputs are valid"))
        .collect();
    let mut actions_rng = ChaCha8Rng::seed_from_u64(1234);
    let mut outcomes = Vec::new();
    let mut configurations = Vec::new();
    for _ in 0..steps {
        if world.is_done() {
            break;
        }
        let actions: Vec<[f64; 4]> = (0..world.num_uavs())
            .map(|_| [(); 4].map(|_| actions_rng.random_range(-0.3..0.3)))
            .collect();
        outcomes.push(world.step(&actions).expect("the test's inputs are valid"));
        configurations.extend(
            (0..world.num_uavs())
                .map(|j| world.configuration(j).expect("the test's inputs are valid")),
        );
    }
    (classes, outcomes, configurations)
}

#[test]
fn same_seed_gives_a_bit_identical_episode_and_other_seeds_differ() {
    let text = hover_scenario("dwell_time = 0.05\nallow_remeasurement = true")
        + &uav_block([20.0, 20.0, 10.0], "")
        + &uav_block([10.0, 30.0, 10.0], "")
        + "[[targets]]\nposition = [20.0, 20.0, 0.5]\n[[targets]]\nposition = [10.0, 30.0, 0.5]\n[[targets]]\nposition = [21.0, 19.0, 0.5]\n"
        + "[[obstacles]]\nposition = [30.0, 10.0, 5.0]\nmotion = { kind = \"bounce\", velocity = [1.0, 2.0, 0.0] }\n";
    let mut world = world_from(&text);
    let a = episode(&mut world, 42, 20);
    let mut other = world.clone();
    let b = episode(&mut other, 42, 20);
    assert_eq!(a, b);
    let readings = |outcomes: &[StepOutcome]| -> Vec<i64> {
        outcomes
            .iter()
            .flat_map(|o| o.events.iter())
            .filter_map(|e| match e {
                Event::Measurement { reading, .. } => Some(*reading),
                _ => None,
            })
            .collect()
    };
    assert!(readings(&a.1).len() > 10);
    let c = episode(&mut world, 43, 20);
    assert_ne!(a.0, c.0, "true classes should differ between seeds");
    assert_ne!(readings(&a.1), readings(&c.1));
    // Batch seeding: index 1 of seed 42 is another stream.
    world.reset_indexed(42, 1);
    let classes_1: Vec<i64> = (0..3).map(|t| world.true_class(t).unwrap()).collect();
    assert_ne!(classes_1, a.0);
}

#[test]
fn moving_obstacles_move_and_block_like_fixed_ones() {
    let text = hover_scenario("")
        + &uav_block([5.0, 5.0, 10.0], "")
        + "[[obstacles]]\nposition = [20.0, 20.0, 5.0]\nmotion = { kind = \"bounce\", velocity = [1.0, 0.0, 0.0] }\n";
    let mut world = world_from(&text);
    world.step(&hold(&world)).unwrap();
    let x = world.obstacle_pose(0).unwrap().translation.vector.x;
    assert!((x - 20.1).abs() < 1e-9, "{x}");
    assert!(world.obstacle_moving(0).unwrap());
}

#[test]
fn step_into_a_reused_outcome_equals_a_fresh_step() {
    let mut scenario = rust_core::scenario::generate(&rust_core::scenario::GeneratorSpec {
        num_uavs: 3,
        workspace_size: [40.0, 40.0, 20.0],
        num_static_obstacles: 4,
        num_targets: 4,
        seed: 5,
        ..Default::default()
    })
    .unwrap();
    scenario.uavs[0].position[2] = 0.4;
    let mut fresh = World::new(scenario).unwrap();
    let mut reused = fresh.clone();
    // A dirty outcome of another size, with an event, must not leak into the next step.
    let mut outcome = StepOutcome {
        information_gain: vec![9.0; 5],
        collided: vec![true; 5],
        events: vec![Event::Discovery {
            uav: 4,
            object: ObjectRef::Target(0),
            substep: 3,
        }],
        terminated: true,
        ..StepOutcome::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut collided, mut after) = (false, 0);
    for _ in 0..30 {
        let mut actions: Vec<[f64; 4]> = (0..3)
            .map(|_| [(); 4].map(|_| rng.random_range(-1.0..1.0)))
            .collect();
        actions[0][2] = -1.0;
        let expected = fresh.step(&actions).unwrap();
        reused.step_into(&actions, &mut outcome).unwrap();
        assert_eq!(outcome, expected);
        collided |= expected.collided[0];
        after += u32::from(collided);
        // A few steps after the crash too (the crashed UAV's entries must be zero again).
        if fresh.is_done() || after > 3 {
            break;
        }
    }
    assert!(collided, "uav_0 should have hit the ground");
}
