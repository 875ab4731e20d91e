//! The policies act in each UAV's action head: under `tracked_velocity` their action is the
//! desired velocity, and the head's tracking loop flies it as the policy's own command would.
use rust_core::flight::ActionHead;
use rust_core::policies::*;
use rust_core::scenario::Scenario;
use rust_core::world::World;

/// `paper_heterogeneous` with every UAV's head set to `head`, reset with seed 3.
fn world(head: ActionHead) -> World {
    let mut scenario = Scenario::builtin("paper_heterogeneous").expect("built-in");
    scenario.uavs.iter_mut().for_each(|u| u.action = head);
    let mut world = World::new(scenario).expect("world");
    world.reset(3);
    world
}

/// Every UAV's configuration after each of `steps` steps flown by `policy`.
fn flight(
    head: ActionHead,
    mut act: impl FnMut(&World, &mut [[f64; 4]]),
    steps: usize,
) -> Vec<[f64; 4]> {
    let mut world = world(head);
    let mut actions = vec![[0.0; 4]; world.num_uavs()];
    let mut configurations = Vec::new();
    for _ in 0..steps {
        act(&world, &mut actions);
        world.step(&actions).expect("step");
        configurations.extend(
            (0..world.num_uavs()).map(|u| world.configuration(u).expect("a UAV of the world")),
        );
    }
    configurations
}

fn largest_gap(a: &[[f64; 4]], b: &[[f64; 4]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(p, q)| (0..4).map(move |i| (p[i] - q[i]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn the_informative_greedy_flies_alike_under_either_head() {
    let mut runs = [ActionHead::Command, ActionHead::TrackedVelocity].map(|head| {
        let mut team = InformativeGreedyTeam::new(2, BaselineParams::default()).unwrap();
        flight(head, |w, a| team.act(w, a).unwrap(), 120)
    });
    // Rounding only: one x / max_speed · max_speed round trip per step.
    let gap = largest_gap(&runs[0], &runs[1]);
    assert!(gap < 1e-6, "the heads part by {gap}");
    // The command actions played through the tracked head are not velocities: they fly elsewhere.
    let mut team = InformativeGreedyTeam::new(2, BaselineParams::default()).unwrap();
    let mut command_world = world(ActionHead::Command);
    let mut commands = Vec::new();
    for _ in 0..120 {
        let mut a = vec![[0.0; 4]; 2];
        team.act(&command_world, &mut a).unwrap();
        command_world.step(&a).unwrap();
        commands.push(a);
    }
    let mut replay = commands.into_iter();
    runs[1] = flight(
        ActionHead::TrackedVelocity,
        |_, a| a.copy_from_slice(&replay.next().unwrap()),
        120,
    );
    assert!(largest_gap(&runs[0], &runs[1]) > 1.0);
}

#[test]
fn apf_flies_alike_under_either_head_until_its_velocity_label_is_clipped() {
    let mut team = ApfTeam::new(2, 0);
    let own = flight(ActionHead::Command, |w, a| team.act(w, a).unwrap(), 100);
    let (mut team, mut step, mut clipped_at) = (ApfTeam::new(2, 0), 0, None);
    let tracked = flight(
        ActionHead::TrackedVelocity,
        |w, a| {
            team.act(w, a).unwrap();
            if clipped_at.is_none() && a.iter().flatten().any(|x| x.abs() >= 1.0) {
                clipped_at = Some(step);
            }
            step += 1;
        },
        100,
    );
    // q̇ + τu is asked for exactly until a component leaves the UAV's rate limits.
    let until = clipped_at.unwrap_or(100);
    assert!(until >= 10, "clipped from step {until}");
    let gap = largest_gap(&own[..2 * until], &tracked[..2 * until]);
    assert!(gap < 1e-6, "the heads part by {gap} within {until} steps");
}
