//! World behaviour against independent references: hand-computed geometry, the flight module's
//! own vehicles integrated step by step, information values recomputed from the beliefs, seeds.
use parry3d_f64::na::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::flight::Vehicle;
use crate::info::Belief;
use crate::scenario::Scenario;

/// A small world: one kinematic UAV at `uav` hovering over a target at `target`, cone FOV of
/// half-angle 0.5 rad and range 20 m, dwell `dwell` s, physics 0.002 s, no obstacles.
fn hover_scenario(extra: &str) -> String {
    format!(
        r#"
physics_dt = 0.002
decision_period = 0.1
{extra}
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
"#
    )
}

fn uav_block(position: [f64; 3], extra: &str) -> String {
    let fov = if extra.contains("fov =") {
        ""
    } else {
        "fov = { shape = \"cone\", half_angle = 0.5, range = 20.0 }"
    };
    format!("\n[[uavs]]\nposition = {position:?}\ndynamics = \"kinematic\"\n{fov}\n{extra}\n")
}

fn world_from(text: &str) -> World {
    World::new(Scenario::from_toml(text).unwrap()).unwrap()
}

fn hold(world: &World) -> Vec<[f64; 4]> {
    vec![[0.0; 4]; world.num_uavs()]
}

#[test]
fn dwell_completes_on_the_expected_substep() {
    // 0.23 s at 0.002 s per sub-step = 115 sub-steps: the reading comes in sub-step 114 (0-based,
    // counted from the first sub-step), i.e. decision step 2 (50 sub-steps each), sub-step 14.
    let text = hover_scenario("dwell_time = 0.23")
        + &uav_block([20.0, 20.0, 10.0], "")
        + "[[targets]]\nposition = [21.0, 20.0, 0.5]\n";
    let mut world = world_from(&text);
    assert_eq!(world.dwell_substeps(), 115);
    for step in 0..2 {
        let outcome = world.step(&hold(&world)).unwrap();
        assert!(
            outcome.events.is_empty(),
            "step {step}: {:?}",
            outcome.events
        );
    }
    assert_eq!(world.dwell_count(0, 0).unwrap(), 100);
    let outcome = world.step(&hold(&world)).unwrap();
    let measurements: Vec<_> = outcome
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Measurement {
                uav,
                target,
                substep,
                bits,
                ..
            } => Some((*uav, *target, *substep, *bits)),
            _ => None,
        })
        .collect();
    assert_eq!(measurements.len(), 1);
    let (uav, target, substep, bits) = measurements[0];
    assert_eq!((uav, target, substep), (0, 0, 14));
    // The entropy drop reported equals the belief's own entropy change from 8 bits.
    let after = world.entropy(0).unwrap();
    assert!((bits - (8.0 - after)).abs() < 1e-9);
    assert!((outcome.information_gain[0] - bits).abs() < 1e-12);
    assert!(world.measured_by(0, 0).unwrap());
    assert_eq!(world.information_value(0, 0).unwrap(), 0.0);
    // Measured once: hovering on gives no second reading.
    for _ in 0..10 {
        if world.is_done() {
            break;
        }
        let outcome = world.step(&hold(&world)).unwrap();
        assert!(outcome.events.is_empty());
    }
    assert_eq!(world.measurements(), 1);
}

#[test]
fn re_measurement_takes_a_reading_every_dwell() {
    let text = hover_scenario("dwell_time = 0.1\nallow_remeasurement = true")
        + &uav_block([20.0, 20.0, 10.0], "")
        + "[[targets]]\nposition = [21.0, 20.0, 0.5]\n";
    let mut world = world_from(&text);
    for _ in 0..4 {
        world.step(&hold(&world)).unwrap();
    }
    // 200 sub-steps, one reading per 50.
    assert_eq!(world.measurements(), 4);
}

#[test]
fn a_target_outside_the_footprint_is_never_measured() {
    // The cone (range 20 m) continues below the ground plane here, so a ball centred in that plane
    // 10 m below the apex touches its slanted side iff the centre is within
    // h·tan α + r / cos α = 10 tan 0.5 + 0.5 / cos 0.5 = 6.03 m: 5.4 m yes, 6.5 m no.
    let text = hover_scenario("dwell_time = 0.0")
        + &uav_block([20.0, 20.0, 10.0], "")
        + "[[targets]]\nposition = [26.5, 20.0, 0.0]\n[[targets]]\nposition = [25.4, 20.0, 0.0]\n";
    // The targets' centres lie in the plane z = 0; the workspace floor is lowered to z = -1 so
    // that the balls are inside it.
    let text = text.replace("min = [0.0, 0.0, 0.0]", "min = [0.0, 0.0, -1.0]");
    let mut world = world_from(&text);
    world.step(&hold(&world)).unwrap();
    assert!(!world.measured_by(0, 0).unwrap());
    assert!(world.measured_by(0, 1).unwrap());
}

#[test]
fn shared_beliefs_keep_cached_values_equal_to_fresh_ones() {
    let text = hover_scenario("dwell_time = 0.0")
        + &uav_block([20.0, 20.0, 10.0], "")
        + &uav_block(
            [30.0, 30.0, 10.0],
            "sensor = { kind = \"range_limited\", lo = 5, hi = 25, sigma = 0.1 }",
        )
        + "[[targets]]\nposition = [20.0, 20.0, 0.5]\n[[targets]]\nposition = [5.0, 5.0, 0.5]\n";
    let mut world = world_from(&text);
    world.step(&hold(&world)).unwrap();
    assert!(world.measured_by(0, 0).unwrap());
    let wide = crate::info::SensorModel::gaussian(5.0, 256).unwrap();
    let precise = crate::info::SensorModel::range_limited(
        5,
        25,
        0.1,
        256,
        crate::info::OutsideRange::Confined,
    )
    .unwrap();
    let fresh = |t: usize, s: &crate::info::SensorModel| {
        world.belief(t).unwrap().information_value(s).unwrap()
    };
    // UAV 0 measured target 0: its own value is 0; UAV 1 sees the updated belief's value.
    assert_eq!(world.information_value(0, 0).unwrap(), 0.0);
    assert!((world.information_value(1, 0).unwrap() - fresh(0, &precise)).abs() < 1e-12);
    assert!((world.information_value(0, 1).unwrap() - fresh(1, &wide)).abs() < 1e-12);
    // Untouched target: still the uniform prior's value.
    let uniform = Belief::uniform(256)
        .unwrap()
        .information_value(&wide)
        .unwrap();
    assert!((world.information_value(0, 1).unwrap() - uniform).abs() < 1e-12);
}

#[test]
fn paper_single_starts_with_80_bits_and_no_measurement() {
    let world = World::new(Scenario::builtin("paper_single").unwrap()).unwrap();
    assert!((world.total_entropy() - 80.0).abs() < 1e-9);
    assert_eq!(world.measurements(), 0);
    assert_eq!(world.num_targets(), 10);
}

/// The sub-step (0-based, over the whole episode) at which a vehicle flown with a constant
/// normalised action from `start` first satisfies `hit`, integrating the flight module's own
/// vehicle independently of the world.
fn first_substep_where(
    world: &World,
    uav: usize,
    action: [f64; 4],
    max_substeps: u32,
    mut hit: impl FnMut(&Vector3<f64>, u32) -> bool,
) -> Option<u32> {
    let spec = &world.scenario().uavs[uav];
    let mut vehicle = Vehicle::new(
        spec.airframe.clone(),
        spec.limits.clone(),
        spec.dynamics,
        world.scenario().physics_dt,
    )
    .unwrap();
    vehicle.reset(Vector3::from(spec.position), spec.yaw);
    vehicle
        .set_command(spec.limits.command_from_normalized(spec.command, &action))
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    (0..max_substeps).find(|&n| {
        vehicle.substep(&mut rng);
        hit(&vehicle.state().position, n)
    })
}

fn collision_events(outcome: &StepOutcome) -> Vec<(usize, CollisionWith, u32)> {
    outcome
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Collision { uav, with, substep } => Some((*uav, *with, *substep)),
            _ => None,
        })
        .collect()
}

#[test]
fn a_uav_flown_into_a_wall_collides_on_the_right_substep() {
    for dynamics in ["kinematic", "full"] {
        // Wall face at x = 24.5; body radius 0.25: contact once x ≥ 24.25.
        let text = hover_scenario("")
            + &format!("\n[[uavs]]\nposition = [20.0, 20.0, 10.0]\ndynamics = \"{dynamics}\"\ncommand = \"velocity\"\n")
            + "[[obstacles]]\nposition = [25.0, 20.0, 10.0]\nshape = { kind = \"cuboid\", half_extents = [0.5, 10.0, 9.0] }\n";
        let mut world = world_from(&text);
        let action = [1.0, 0.0, 0.0, 0.0];
        let expected = first_substep_where(&world, 0, action, 100_000, |p, _| p.x + 0.25 >= 24.5)
            .expect("the vehicle reaches the wall");
        let mut seen = None;
        for step in 0..1000u32 {
            let outcome = world.step(&[action]).unwrap();
            let events = collision_events(&outcome);
            if let Some(&(uav, with, substep)) = events.first() {
                assert_eq!((uav, with), (0, CollisionWith::Obstacle(0)));
                assert!(outcome.collided[0]);
                seen = Some(step * world.substeps() + substep);
                break;
            }
        }
        assert_eq!(seen, Some(expected), "{dynamics}");
        assert!(!world.alive()[0]);
        assert!(world.terminated());
        assert!(matches!(
            world.step(&[action]),
            Err(crate::Error::InvalidState(_))
        ));
    }
}

#[test]
fn two_uavs_flown_at_each_other_collide_on_the_right_substep() {
    let text = hover_scenario("")
        + "\n[[uavs]]\nposition = [15.0, 20.0, 10.0]\ndynamics = \"kinematic\"\ncommand = \"velocity\"\n"
        + "\n[[uavs]]\nposition = [25.0, 20.0, 10.0]\ndynamics = \"kinematic\"\ncommand = \"velocity\"\n";
    let mut world = world_from(&text);
    let (right, left) = ([1.0, 0.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0]);
    // By symmetry they meet when each has covered 5 − 0.25 m: x_0 + 0.25 ≥ 20 − 0.25 + ... i.e.
    // the gap 25 − 15 − 2·travel ≤ 0.5.
    let expected =
        first_substep_where(&world, 0, right, 100_000, |p, _| 2.0 * (20.0 - p.x) <= 0.5).unwrap();
    let mut seen = Vec::new();
    for step in 0..1000u32 {
        let outcome = world.step(&[right, left]).unwrap();
        let events = collision_events(&outcome);
        if !events.is_empty() {
            seen = events
                .iter()
                .map(|&(u, w, s)| (u, w, step * world.substeps() + s))
                .collect();
            break;
        }
    }
    assert_eq!(
        seen,
        vec![
            (0, CollisionWith::Uav(1), expected),
            (1, CollisionWith::Uav(0), expected)
        ]
    );
}

#[test]
fn flying_into_the_ground_and_out_of_the_workspace_is_reported() {
    let text = hover_scenario("")
        + &uav_block([20.0, 20.0, 2.0], "command = \"velocity\"")
        + &uav_block([38.0, 20.0, 10.0], "command = \"velocity\"");
    let mut world = world_from(&text);
    let actions = [[0.0, 0.0, -1.0, 0.0], [1.0, 0.0, 0.0, 0.0]];
    let mut found = Vec::new();
    for _ in 0..200 {
        if world.is_done() {
            break;
        }
        let outcome = world.step(&actions).unwrap();
        found.extend(
            collision_events(&outcome)
                .into_iter()
                .map(|(u, w, _)| (u, w)),
        );
    }
    found.sort_by_key(|(u, _)| *u);
    assert_eq!(
        found,
        vec![(0, CollisionWith::Ground), (1, CollisionWith::OutOfBounds)]
    );
}

#[test]
fn free_flight_reports_no_collision() {
    let mut world = World::new(Scenario::builtin("paper_single").unwrap()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..100 {
        // Gentle random accelerations around hover, far from every obstacle for 10 s.
        let action = [
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.1..0.1),
            0.0,
        ];
        let outcome = world.step(&[action]).unwrap();
        assert!(collision_events(&outcome).is_empty());
    }
    assert!(world.alive()[0]);
}

#[test]
fn unknown_targets_are_discovered_within_range_and_invisible_before() {
    let text = hover_scenario("dwell_time = 0.0")
        + &uav_block([10.0, 10.0, 10.0], "detection_range = 15.0")
        + "[[targets]]\nposition = [10.0, 10.0, 0.5]\nknown = false\n"
        + "[[targets]]\nposition = [35.0, 35.0, 0.5]\nknown = false\n"
        + "[[obstacles]]\nposition = [10.0, 22.0, 3.0]\nknown = false\n";
    let mut world = world_from(&text);
    assert!(!world.target_known(0).unwrap());
    let outcome = world.step(&hold(&world)).unwrap();
    let discoveries: Vec<_> = outcome
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Discovery {
                uav,
                object,
                substep,
            } => Some((*uav, *object, *substep)),
            _ => None,
        })
        .collect();
    // Target 0 is 9.5 m away, the cube's nearest face 11.5 m: both found in sub-step 0; target 1
    // (35 m away) is not.
    assert_eq!(
        discoveries,
        vec![(0, ObjectRef::Target(0), 0), (0, ObjectRef::Obstacle(0), 0)]
    );
    assert!(world.target_known(0).unwrap() && !world.target_known(1).unwrap());
    assert_eq!(world.information_value(0, 1).unwrap(), 0.0);
    assert!(world.measured_by(0, 0).unwrap());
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
        crate::Error::InvalidAction {
            agent: "uav_1".into(),
            message: "action[2] is not finite (NaN)".into()
        }
    );
    let err = world.step(&[[0.0; 4]]).unwrap_err();
    assert!(matches!(err, crate::Error::InvalidAction { ref agent, .. } if agent == "actions"));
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
        Err(crate::Error::InvalidState(_))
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
        .map(|t| world.true_class(t).unwrap())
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
        outcomes.push(world.step(&actions).unwrap());
        configurations.extend((0..world.num_uavs()).map(|j| world.configuration(j).unwrap()));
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
fn planner_distances_match_hand_geometry() {
    let text = hover_scenario("")
        + &uav_block([5.0, 5.0, 10.0], "fov = { shape = \"ball\", radius = 2.0 }")
        + "[[targets]]\nposition = [5.0, 15.0, 10.0]\nshape = { kind = \"ball\", radius = 1.0 }\n"
        + "[[obstacles]]\nposition = [15.0, 5.0, 10.0]\nshape = { kind = \"cuboid\", half_extents = [1.0, 1.0, 1.0] }\n";
    let world = world_from(&text);
    let q = world.configuration(0).unwrap();
    // Ball FOV (r = 2) to ball target (r = 1) 10 m apart: 7 m, pulling along +y.
    let rho = world.target_distance(0, 0, &q).unwrap();
    assert!((rho.distance - 7.0).abs() < 1e-9);
    assert!((rho.gradient[1] + 1.0).abs() < 1e-9);
    // Body (r = 0.25) to the cube face at x = 14: 8.75 m.
    let zeta = world.obstacle_distance(0, 0, &q, 100.0).unwrap();
    assert!((zeta.distance - 8.75).abs() < 1e-9);
    let mut near = Vec::new();
    world.obstacles_near(0, &q, 9.0, &mut near).unwrap();
    assert_eq!(near, vec![0]);
    world.obstacles_near(0, &q, 5.0, &mut near).unwrap();
    assert!(near.is_empty());
    assert!(world.configuration_free(0, &q).unwrap());
    assert!(!world
        .configuration_free(0, &[14.5, 5.0, 10.0, 0.0])
        .unwrap());
}

#[test]
fn observed_distances_match_hand_geometry_and_the_planner_at_the_current_pose() {
    let text = hover_scenario("")
        + &uav_block([5.0, 5.0, 10.0], "yaw = 0.7")
        + "[[targets]]\nposition = [5.0, 25.0, 0.5]\n"
        + "[[obstacles]]\nposition = [15.0, 5.0, 10.0]\nyaw = 0.4\nshape = { kind = \"cuboid\", half_extents = [1.0, 1.0, 1.0] }\n"
        + "[[obstacles]]\nposition = [5.0, 12.0, 10.0]\nshape = { kind = \"ball\", radius = 1.5 }\n";
    let world = world_from(&text);
    let q = world.configuration(0).unwrap();
    // Cone of half-angle 0.5 rad, range 20 m, apex at (5, 5, 10): the target ball (r = 0.5) at
    // 20 m horizontally, 9.5 m down. In the vertical plane through the axis and the target's
    // centre (r = 20, z = -9.5 from the apex) the nearest point is on the slant side, so
    // ρ = 20 cos 0.5 - 9.5 sin 0.5 - 0.5 (distance to the side's line, minus the radius).
    let rho = world.current_target_separation(0, 0).unwrap();
    let expected = 20.0 * 0.5f64.cos() - 9.5 * 0.5f64.sin() - 0.5;
    assert!(
        (rho.distance - expected).abs() < 1e-9,
        "{rho:?} vs {expected}"
    );
    let planner = world.target_distance(0, 0, &q).unwrap();
    assert!((rho.distance - planner.distance).abs() < 1e-9);
    let towards = planner.closest_on_other - planner.closest_on_carried;
    assert!((rho.towards - towards).norm() < 1e-9);
    // Body ball (r = 0.25) to the ball obstacle 7 m away along +y: 5.25 m, pointing +y.
    let ball = world.current_obstacle_separation(0, 1, 15.0).unwrap();
    assert!((ball.distance - 5.25).abs() < 1e-12);
    assert!((ball.towards - Vector3::new(0.0, 5.25, 0.0)).norm() < 1e-12);
    // The turned cube, against the planner's ζ; and beyond the range it is infinite.
    let cube = world.current_obstacle_separation(0, 0, 15.0).unwrap();
    let zeta = world.obstacle_distance(0, 0, &q, 15.0).unwrap();
    assert!((cube.distance - zeta.distance).abs() < 1e-9);
    assert!((cube.towards - (zeta.closest_on_other - zeta.closest_on_carried)).norm() < 1e-9);
    let far = world.current_obstacle_separation(0, 0, 5.0).unwrap();
    assert_eq!(far.distance, f64::INFINITY);
    let (mut near, mut hits) = (Vec::new(), Vec::new());
    world
        .obstacles_near_now(0, 15.0, &mut near, &mut hits)
        .unwrap();
    assert_eq!(near, vec![0, 1]);
}

#[test]
fn step_into_a_reused_outcome_equals_a_fresh_step() {
    let mut scenario = crate::scenario::generate(&crate::scenario::GeneratorSpec {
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
