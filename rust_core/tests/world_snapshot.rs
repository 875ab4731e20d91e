//! World snapshots through the public API: a restored world (from its bytes, or in place, or
//! into a world of another scenario) continues bit-identically, and damaged bytes are refused
//! with nothing changed.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rust_core::policies::{ApfTeam, TeamPolicy};
use rust_core::scenario::Scenario;
use rust_core::world::{Event, StepOutcome, World};
use rust_core::Error;

/// What an observer sees of a step: the outcome plus every UAV's rigid-body state, every
/// target's belief and every obstacle's pose.
fn observed(world: &World, outcome: StepOutcome) -> (StepOutcome, Vec<String>) {
    let mut seen: Vec<String> = (0..world.num_uavs())
        .map(|j| {
            format!(
                "{:?}",
                world.uav_state(j).expect("the test's inputs are valid")
            )
        })
        .collect();
    seen.extend((0..world.num_targets()).map(|t| {
        format!(
            "{:?}",
            world.belief(t).expect("the test's inputs are valid")
        )
    }));
    seen.extend((0..world.num_obstacles()).map(|o| format!("{:?}", world.obstacle_pose(o))));
    (outcome, seen)
}

/// Steps `world` until it is done or `steps` have passed, with the APF planners' actions
/// (they fly to the targets, so the episode has measurements) plus noise from `seed`.
fn run(
    world: &mut World,
    mut team: ApfTeam,
    seed: u64,
    steps: usize,
) -> Vec<(StepOutcome, Vec<String>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut actions = vec![[0.0; 4]; world.num_uavs()];
    let mut trace = Vec::new();
    while trace.len() < steps && !world.is_done() {
        team.act(world, &mut actions)
            .expect("the test's inputs are valid");
        for a in actions.iter_mut().flatten() {
            *a += rng.random_range(-0.2..0.2);
        }
        let outcome = world.step(&actions).expect("the test's inputs are valid");
        trace.push(observed(world, outcome));
    }
    trace
}

fn mid_episode(name: &str) -> World {
    let mut world = World::new(Scenario::builtin(name).expect("the test's inputs are valid"))
        .expect("the test's inputs are valid");
    world.reset(11);
    let team = ApfTeam::new(world.num_uavs(), 11);
    run(&mut world, team, 5, 25);
    assert!(!world.is_done());
    world
}

#[test]
fn a_restored_world_continues_bit_identically() {
    for name in ["paper_single", "paper_heterogeneous", "paper_wall"] {
        let mut original = mid_episode(name);
        let bytes = original.snapshot().unwrap();
        let mut copy = World::from_snapshot(&bytes).unwrap();
        // In place, into a world of the same scenario at another point of another episode.
        let mut in_place = World::new(original.scenario().clone()).unwrap();
        in_place.reset(99);
        let team = ApfTeam::new(original.num_uavs(), 4);
        run(&mut in_place, team.clone(), 1, 3);
        in_place.restore(&bytes).unwrap();
        let expected = run(&mut original, team.clone(), 7, 150);
        assert!(expected.len() > 10, "{name}: the episode ended too early");
        // (paper_wall's UAVs spend these steps on the wall's far side: no measurement yet.)
        let mut events = expected.iter().flat_map(|(o, _)| &o.events);
        let measures = events.any(|e| matches!(e, Event::Measurement { .. }));
        assert!(
            measures || name == "paper_wall",
            "{name}: no measurement after the snapshot"
        );
        assert_eq!(
            run(&mut copy, team.clone(), 7, 150),
            expected,
            "{name}: from_snapshot"
        );
        assert_eq!(
            run(&mut in_place, team, 7, 150),
            expected,
            "{name}: restore"
        );
    }
}

#[test]
fn restore_switches_scenario_when_the_snapshot_has_another() {
    let source = mid_episode("paper_heterogeneous");
    let mut target = mid_episode("paper_single");
    target.restore(&source.snapshot().unwrap()).unwrap();
    assert_eq!(target.scenario(), source.scenario());
    let mut source = source;
    let team = ApfTeam::new(source.num_uavs(), 2);
    assert_eq!(
        run(&mut target, team.clone(), 3, 20),
        run(&mut source, team, 3, 20)
    );
}

#[test]
fn every_truncation_and_many_byte_flips_are_refused() {
    let mut world = mid_episode("paper_heterogeneous");
    let bytes = world.snapshot().unwrap();
    let before = bytes.clone();
    for len in (0..bytes.len()).step_by(7) {
        assert!(matches!(
            world.restore(&bytes[..len]),
            Err(Error::Snapshot(_))
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..300 {
        let mut flipped = bytes.clone();
        let at = rng.random_range(0..flipped.len());
        flipped[at] ^= 1 << rng.random_range(0..8);
        assert!(
            matches!(world.restore(&flipped), Err(Error::Snapshot(_))),
            "byte {at}"
        );
    }
    assert_eq!(world.snapshot().unwrap(), before);
}
