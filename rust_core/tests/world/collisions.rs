//! Collisions with walls, other UAVs, the ground and the workspace boundary.
use parry3d_f64::na::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use rust_core::flight::Vehicle;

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
    .expect("the test's inputs are valid");
    vehicle.reset(Vector3::from(spec.position), spec.yaw);
    vehicle
        .set_command(spec.limits.command_from_normalized(spec.command, &action))
        .expect("the test's inputs are valid");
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
            Err(rust_core::Error::InvalidState(_))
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
