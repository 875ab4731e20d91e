//! The look-ahead planner against its references: the informative greedy (rollouts = 0), its
//! own runs (seeds), and pairs of worlds that differ only in what the team cannot know.
use super::*;
use crate::policies::goal_features::GOAL_FEATURES;
use crate::policies::{InformativeGreedyTeam, TeamPolicy};
use crate::scenario::{generate, GeneratorSpec, Scenario, TargetSpec};
use crate::world::{Event, ObjectRef, World};

/// Four UAVs, ten targets (every class fixed, so that resets draw nothing for them) and twelve
/// fixed obstacles on a 60 m square.
pub(crate) fn scenario() -> Scenario {
    let mut s = generate(&GeneratorSpec {
        num_uavs: 4,
        num_targets: 10,
        num_static_obstacles: 12,
        num_moving_obstacles: 0,
        workspace_size: [60.0, 60.0, 20.0],
        seed: 5,
        ..GeneratorSpec::default()
    })
    .expect("generated");
    for (i, t) in s.targets.iter_mut().enumerate() {
        t.true_class = Some(1 + (i as i64) % s.num_classes as i64);
    }
    s.max_steps = 400;
    s
}

fn params() -> LookaheadParams {
    LookaheadParams {
        rollouts: 2,
        distance_budget: 60.0,
        ..LookaheadParams::default()
    }
}

/// Plays `team` on `world` from its reset until `stop(outcome events)` or the episode's end;
/// the actions of every step, and whether `stop` ended it.
pub(crate) fn play<P: TeamPolicy>(
    world: &mut World,
    team: &mut P,
    steps: usize,
    mut stop: impl FnMut(&[Event]) -> bool,
) -> Vec<Vec<[f64; 4]>> {
    let mut played = Vec::new();
    for _ in 0..steps {
        if world.is_done() {
            break;
        }
        let mut actions = vec![[0.0; 4]; world.num_uavs()];
        team.act(world, &mut actions).expect("decides");
        let outcome = world.step(&actions).expect("steps");
        played.push(actions);
        if stop(&outcome.events) {
            break;
        }
    }
    played
}

#[test]
fn no_rollouts_is_the_informative_greedy_action_for_action() {
    let settings = [(0, 3, false), (4, 1, false), (0, 3, true), (4, 1, true)];
    for (rollouts, candidates, privileged) in settings {
        let params = LookaheadParams {
            rollouts,
            candidates,
            privileged,
            ..params()
        };
        let (mut a, mut b) = (
            World::new(scenario()).unwrap(),
            World::new(scenario()).unwrap(),
        );
        a.reset(3);
        b.reset(3);
        let mut lookahead = LookaheadTeam::new(4, 3, params).unwrap();
        let mut greedy = InformativeGreedyTeam::new(4, Default::default()).unwrap();
        let ours = play(&mut a, &mut lookahead, 400, |_| false);
        let theirs = play(&mut b, &mut greedy, 400, |_| false);
        assert!(ours.len() > 100, "a long episode");
        assert_eq!(
            ours, theirs,
            "rollouts {rollouts}, candidates {candidates}, privileged {privileged}"
        );
        assert_eq!(lookahead.stats().rollouts, 0);
    }
}

/// The episode of a fresh world of `scenario` reset with `seed`, played by the planner seeded 9.
fn planned(
    scenario: Scenario,
    seed: u64,
    params: LookaheadParams,
) -> (Vec<Vec<[f64; 4]>>, LookaheadStats) {
    let mut world = World::new(scenario).unwrap();
    world.reset(seed);
    let mut team = LookaheadTeam::new(world.num_uavs(), 9, params).unwrap();
    team.reset(9);
    let actions = play(&mut world, &mut team, 250, |_| false);
    (actions, team.stats())
}

#[test]
fn the_planner_is_deterministic_per_seed_and_switches_away_from_the_greedy() {
    let (first, stats) = planned(scenario(), 1, params());
    let (again, stats_again) = planned(scenario(), 1, params());
    assert_eq!(first, again);
    assert_eq!(stats, stats_again);
    // Not vacuous: it simulated, chose and sometimes left the greedy's goal.
    assert!(
        stats.rollouts > 0 && stats.choices > 0 && stats.switches > 0,
        "{stats:?}"
    );
    // Its seed matters: other rollout seeds make other choices somewhere.
    let reseeded = LookaheadParams {
        seed: 1,
        ..params()
    };
    let (other, other_stats) = planned(scenario(), 1, reseeded);
    assert!(
        other != first || other_stats != stats,
        "the rollout seed changed nothing"
    );
}

/// `scenario()` with every hidden class moved to the next class.
fn other_classes() -> Scenario {
    let mut s = scenario();
    for t in s.targets.iter_mut() {
        t.true_class = t.true_class.map(|c| 1 + c % s.num_classes as i64);
    }
    s
}

/// The actions from the reset with `seed` of a fresh world of `scenario`, played by the planner
/// seeded `seed`, up to the step of the first reading; and the planner's counts.
fn until_first_reading(
    scenario: Scenario,
    seed: u64,
    params: LookaheadParams,
) -> (Vec<Vec<[f64; 4]>>, LookaheadStats) {
    let until_reading = |events: &[Event]| {
        events
            .iter()
            .any(|e| matches!(e, Event::Measurement { .. }))
    };
    let mut world = World::new(scenario).unwrap();
    world.reset(seed);
    let mut team = LookaheadTeam::new(4, seed, params).unwrap();
    let actions = play(&mut world, &mut team, 400, until_reading);
    (actions, team.stats())
}

#[test]
fn worlds_differing_only_in_hidden_classes_get_the_same_decisions_until_a_reading() {
    assert_ne!(
        other_classes().targets[0].true_class,
        scenario().targets[0].true_class
    );
    let (ours, stats) = until_first_reading(scenario(), 2, params());
    let (theirs, their_stats) = until_first_reading(other_classes(), 2, params());
    assert_eq!(ours, theirs);
    assert_eq!(stats, their_stats);
    // Not vacuous: decisions with rollouts came before the first reading.
    assert!(
        stats.rollouts > 0 && ours.len() > 5,
        "{stats:?}, {} steps",
        ours.len()
    );
}

/// `scenario()` with range-limited sensors (precise for classes 1 and 2 only) and target `t`'s
/// class in that range when `t % 2 == parity`, the last class otherwise.
fn ranged(parity: usize) -> Scenario {
    let mut s = scenario();
    for u in s.uavs.iter_mut() {
        u.sensor = crate::scenario::SensorSpec::RangeLimited {
            lo: 1,
            hi: 2,
            sigma: 0.3,
            outside: Default::default(),
        };
    }
    let last = s.num_classes as i64;
    for (t, target) in s.targets.iter_mut().enumerate() {
        target.true_class = Some(if t % 2 == parity { 1 } else { last });
    }
    s
}

#[test]
fn the_privileged_planner_reads_the_hidden_classes_before_any_reading() {
    // Two worlds that differ only in which targets a reading can classify (hidden classes in
    // the sensors' precise range or not): the fair planner cannot tell them apart before its
    // first reading, the privileged planner's rollouts read the true classes and choose
    // otherwise from the first step (seed 3: found by trying seeds 0..6).
    let privileged = LookaheadParams {
        privileged: true,
        rollouts: 4,
        candidates: 3,
        horizon: 150,
        ..params()
    };
    let fair = LookaheadParams {
        privileged: false,
        ..privileged.clone()
    };
    let (ours, _) = until_first_reading(ranged(0), 3, fair.clone());
    let (theirs, _) = until_first_reading(ranged(1), 3, fair);
    assert_eq!(
        ours, theirs,
        "the fair planner is told nothing of the classes"
    );
    let (ours, stats) = until_first_reading(ranged(0), 3, privileged.clone());
    let (theirs, their_stats) = until_first_reading(ranged(1), 3, privileged);
    assert!(stats.rollouts > 0 && ours.len() > 5, "{stats:?}");
    assert_ne!(ours[0], theirs[0], "{stats:?} against {their_stats:?}");
}

/// `plain` with an unknown target and an unknown fixed obstacle 6 m from target `by`, in two of
/// eight directions, the first pair the engine accepts (inside the workspace, clear of the other
/// objects), the target's tried toward the workspace's centre first.
fn with_hidden_objects(plain: &Scenario, by: usize) -> Option<Scenario> {
    let near = plain.targets[by].position;
    let centre = [
        0.5 * (plain.workspace.min[0] + plain.workspace.max[0]),
        0.5 * (plain.workspace.min[1] + plain.workspace.max[1]),
    ];
    let inwards = (centre[1] - near[1]).atan2(centre[0] - near[0]);
    let offset = |k: usize| {
        let angle = inwards + k as f64 * std::f64::consts::FRAC_PI_4;
        [6.0 * angle.cos(), 6.0 * angle.sin()]
    };
    let placed = |t: usize, o: usize| {
        let mut s = plain.clone();
        let (dt, dw) = (offset(t), offset(o));
        s.targets.push(TargetSpec {
            position: [near[0] + dt[0], near[1] + dt[1], near[2]],
            known: false,
            true_class: Some(1),
            ..plain.targets[by].clone()
        });
        let mut wall = plain.obstacles[0].clone();
        wall.position = [near[0] + dw[0], near[1] + dw[1], wall.position[2]];
        wall.known = false;
        s.obstacles.push(wall);
        World::new(s.clone()).ok().map(|_| s)
    };
    (0..8)
        .flat_map(|t| (1..8).map(move |o| (t, (t + o) % 8)))
        .find_map(|(t, o)| placed(t, o))
}

#[test]
fn undiscovered_objects_change_no_decision_before_their_discovery() {
    // An unknown target and an unknown fixed obstacle beside one known target, for each known
    // target in turn: rollouts that knew of them would fly and score differently, while the
    // real UAVs find them only after some decisions.
    let plain = scenario();
    let (extra_target, extra_obstacle) = (plain.targets.len(), plain.obstacles.len());
    let until_found = |events: &[Event]| {
        events.iter().any(|e| {
            matches!(e, Event::Discovery { object: ObjectRef::Target(t), .. } if *t == extra_target)
                || matches!(e, Event::Discovery { object: ObjectRef::Obstacle(o), .. } if *o == extra_obstacle)
        })
    };
    let run = |s: Scenario, steps: usize, stop: &dyn Fn(&[Event]) -> bool| {
        let mut world = World::new(s).unwrap();
        world.reset(4);
        let mut team = LookaheadTeam::new(4, 4, params()).unwrap();
        let actions = play(&mut world, &mut team, steps, stop);
        (actions, team.stats())
    };
    let mut compared = 0;
    for by in 0..plain.targets.len() {
        let Some(hidden) = with_hidden_objects(&plain, by) else {
            continue;
        };
        let (theirs, their_stats) = run(hidden, 400, &until_found);
        // Up to the step in which the hidden world's UAVs found one of them, the same actions.
        let (ours, stats) = run(plain.clone(), theirs.len(), &|_| false);
        assert_eq!(ours, theirs, "hidden objects by target {by}");
        assert_eq!(stats, their_stats, "hidden objects by target {by}");
        // Counted when not vacuous: decisions with rollouts came before the discovery.
        if stats.rollouts > 0 && theirs.len() > 5 {
            compared += 1;
        }
    }
    assert!(compared >= 3, "only {compared} placements found late");
}

#[test]
fn bad_parameters_name_the_field() {
    let cases = [
        (
            LookaheadParams {
                candidates: 0,
                ..params()
            },
            "candidates",
        ),
        (
            LookaheadParams {
                rollouts: 1001,
                ..params()
            },
            "rollouts",
        ),
        (
            LookaheadParams {
                distance_budget: f64::NAN,
                ..params()
            },
            "distance_budget",
        ),
        (
            LookaheadParams {
                distance_budget: -1.0,
                ..params()
            },
            "distance_budget",
        ),
        (
            LookaheadParams {
                horizon: 2_000_000,
                ..params()
            },
            "horizon",
        ),
        (
            LookaheadParams {
                base: crate::policies::BaselineParams {
                    cell_size: 0.0,
                    ..Default::default()
                },
                ..params()
            },
            "base.cell_size",
        ),
    ];
    for (bad, field) in cases {
        match LookaheadTeam::new(4, 0, bad) {
            Err(crate::Error::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}

#[test]
fn recording_changes_no_decision_and_holds_every_scored_choice() {
    for candidates in [2, 3] {
        let params = LookaheadParams {
            candidates,
            ..params()
        };
        let (plain, plain_stats) = planned(scenario(), 1, params.clone());
        let mut world = World::new(scenario()).unwrap();
        world.reset(1);
        let mut team = LookaheadTeam::new(world.num_uavs(), 9, params).unwrap();
        team.reset(9);
        team.record_choices(true);
        let recorded_actions = play(&mut world, &mut team, 250, |_| false);
        assert_eq!(recorded_actions, plain, "recording changed a decision");
        let choices = team.take_choices();
        let stats = team.stats();
        assert_eq!(stats, plain_stats);
        // One record per candidate beyond the greedy's own at every choice.
        assert!(choices.len() as u64 >= stats.choices, "{stats:?}");
        assert!(choices.len() as u64 <= stats.choices * (candidates as u64 - 1));
        if candidates == 2 {
            // One candidate per choice: its recorded gain is what the switch rule read.
            let switched = choices
                .iter()
                .filter(|c| c.gain > c.standard_error.max(1e-9))
                .count();
            assert_eq!(switched as u64, stats.switches);
        }
        for c in &choices {
            assert_ne!(c.greedy_goal, c.candidate);
            // Feature 0 is each goal's information value, positive for every candidate.
            assert!(c.features[0] > 0.0 && c.features[GOAL_FEATURES] > 0.0);
            assert!(c.features.iter().all(|v| v.is_finite()), "{c:?}");
        }
        assert!(team.take_choices().is_empty(), "taken once");
    }
}
