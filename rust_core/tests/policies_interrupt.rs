//! Interrupted decisions of the grid baselines: stopped at various polls, a team decides
//! afterwards exactly as an untouched copy (same actions, step by step).
use rust_core::policies::grid::BaselineParams;
use rust_core::policies::{
    InformativeGreedyTeam, LookaheadParams, LookaheadTeam, PrivilegedRoutingTeam, TeamPolicy,
};
use rust_core::scenario::{generate, GeneratorSpec, Scenario};
use rust_core::world::World;
use rust_core::Error;
use std::fmt::Debug;

/// Steps a reference team and a team whose hook interrupts it at the triangular poll counts
/// (1, 3, 6, 10, ... counted over the whole run, so gaps grow and every decision completes),
/// each interrupted decision made again until it completes; the actions must be the
/// reference's at every step. Returns how many calls were interrupted.
///
/// It stops once [`ENOUGH_INTERRUPTS`] calls were interrupted and [`ENOUGH_STEPS`] decisions
/// made (the first builds the grid, the later ones re-use it and plan after flying): the rest
/// of the 30 steps would check the same again, and the grid searches of small cells take
/// minutes per run in a debug build.
fn interrupted_team_acts_as_the_untouched_one<P: TeamPolicy>(
    scenario: &str,
    make: impl Fn(usize) -> P,
) -> usize {
    let scenario = match scenario {
        // Many targets (route searches long enough to poll) and a short hold timeout (UAVs give
        // targets up, and the team plans again after flying).
        "generated" => generate(&GeneratorSpec {
            num_uavs: 3,
            num_targets: 40,
            workspace_size: [60.0, 60.0, 20.0],
            seed: 2,
            ..GeneratorSpec::default()
        })
        .expect("generated"),
        name => Scenario::builtin(name).expect("builtin"),
    };
    let r = scenario.uavs.len();
    let mut world = World::new(scenario.clone()).expect("the test's inputs are valid");
    let mut reference_world = World::new(scenario).expect("the test's inputs are valid");
    let (mut team, mut reference) = (make(r), make(r));
    let (mut polls, mut next_stop, mut gap) = (0, 1, 1);
    let mut hook = || {
        polls += 1;
        let stop = polls == next_stop;
        if stop {
            gap += 1;
            next_stop += gap;
        }
        stop
    };
    let mut interrupted = 0;
    for step in 0..30 {
        if world.is_done() {
            break;
        }
        let mut expected = vec![[0.0; 4]; r];
        reference
            .act(&reference_world, &mut expected)
            .expect("the test's inputs are valid");
        let mut actions = vec![[0.0; 4]; r];
        loop {
            match team.act_interruptible(&world, &mut actions, &mut hook) {
                Err(Error::Interrupted) => interrupted += 1,
                other => break other.expect("the test's inputs are valid"),
            }
        }
        assert_eq!(actions, expected, "step {step}");
        if interrupted >= ENOUGH_INTERRUPTS && step + 1 >= ENOUGH_STEPS {
            break;
        }
        world.step(&actions).expect("the test's inputs are valid");
        reference_world
            .step(&expected)
            .expect("the test's inputs are valid");
    }
    interrupted
}

/// Interrupted calls after which [`interrupted_team_acts_as_the_untouched_one`] may stop.
const ENOUGH_INTERRUPTS: usize = 5;
/// Decisions after which it may stop.
const ENOUGH_STEPS: usize = 3;

/// Decisions on the generated scenario after the first (which builds the team's grid, a cache
/// it keeps) interrupted at their last poll (late: once the team has drawn from its route
/// sampler and built routes): the team's progress is exactly as before the call, and the
/// decision made again equals an untouched team's. Returns how many were interrupted.
fn interrupted_at_the_last_poll_changes_no_progress<P: TeamPolicy>(
    make: impl Fn(usize) -> P,
) -> usize
where
    P::Progress: PartialEq + Debug,
{
    let scenario = generate(&GeneratorSpec {
        num_uavs: 3,
        num_targets: 40,
        workspace_size: [60.0, 60.0, 20.0],
        seed: 2,
        ..GeneratorSpec::default()
    })
    .expect("generated");
    let mut world = World::new(scenario).expect("the test's inputs are valid");
    let r = world.num_uavs();
    let (mut team, mut reference) = (make(r), make(r));
    let (mut expected, mut actions) = (vec![[0.0; 4]; r], vec![[0.0; 4]; r]);
    let mut interrupted = 0;
    for step in 0..12 {
        let mut polls = 0;
        let mut count = || {
            polls += 1;
            false
        };
        reference
            .act_interruptible(&world, &mut expected, &mut count)
            .expect("the test's inputs are valid");
        if step > 0 && polls > 0 {
            let before = team.progress();
            let mut seen = 0;
            let mut last = || {
                seen += 1;
                seen == polls
            };
            let result = team.act_interruptible(&world, &mut actions, &mut last);
            assert!(
                matches!(result, Err(Error::Interrupted)),
                "step {step}: {result:?}"
            );
            assert_eq!(team.progress(), before, "step {step}");
            interrupted += 1;
        }
        team.act(&world, &mut actions)
            .expect("the test's inputs are valid");
        assert_eq!(actions, expected, "step {step}");
        world.step(&actions).expect("the test's inputs are valid");
    }
    interrupted
}

#[test]
fn a_privileged_routing_decision_interrupted_late_changes_no_progress() {
    // The default cells (a small grid: the polls fall in the route search, after the sampler
    // has drawn) and a short hold timeout (re-plans).
    let params = BaselineParams {
        hold_timeout: 0.3,
        ..BaselineParams::default()
    };
    let interrupted = interrupted_at_the_last_poll_changes_no_progress(|r| {
        PrivilegedRoutingTeam::new(r, 7, params.clone()).unwrap()
    });
    assert!(interrupted >= 1, "no decision interrupted");
}

/// Small cells (a grid and fields large enough to be polled several times per decision), and
/// a short hold timeout (targets given up, then a plan after flying).
fn impatient() -> BaselineParams {
    BaselineParams {
        cell_size: 0.5,
        hold_timeout: 0.3,
        ..BaselineParams::default()
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "grid searches of 0.5 m cells take minutes unoptimised: runs in make rust-test"
)]
fn an_interrupted_informative_greedy_decision_changes_nothing() {
    for scenario in ["paper_heterogeneous", "generated"] {
        let interrupted = interrupted_team_acts_as_the_untouched_one(scenario, |r| {
            InformativeGreedyTeam::new(r, impatient()).unwrap()
        });
        assert!(
            interrupted >= ENOUGH_INTERRUPTS,
            "{scenario}: only {interrupted} calls interrupted"
        );
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "grid searches of 0.5 m cells take minutes unoptimised: runs in make rust-test"
)]
fn an_interrupted_privileged_routing_decision_changes_nothing() {
    for scenario in ["paper_heterogeneous", "generated"] {
        let interrupted = interrupted_team_acts_as_the_untouched_one(scenario, |r| {
            PrivilegedRoutingTeam::new(r, 7, impatient()).unwrap()
        });
        assert!(
            interrupted >= ENOUGH_INTERRUPTS,
            "{scenario}: only {interrupted} calls interrupted"
        );
    }
}

#[test]
fn an_interrupted_lookahead_decision_changes_nothing() {
    // Rollouts poll every UAV's sub-steps: decisions with rollouts are interrupted inside them,
    // at many depths (the triangular poll counts), and put back.
    for scenario in ["paper_heterogeneous", "generated"] {
        let interrupted = interrupted_team_acts_as_the_untouched_one(scenario, |r| {
            let params = LookaheadParams {
                rollouts: 2,
                distance_budget: 60.0,
                ..LookaheadParams::default()
            };
            LookaheadTeam::new(r, 5, params).unwrap()
        });
        assert!(
            interrupted >= ENOUGH_INTERRUPTS,
            "{scenario}: only {interrupted} calls interrupted"
        );
    }
}

#[test]
fn a_lookahead_decision_interrupted_late_changes_no_progress() {
    let interrupted = interrupted_at_the_last_poll_changes_no_progress(|r| {
        let params = LookaheadParams {
            rollouts: 2,
            distance_budget: 60.0,
            ..LookaheadParams::default()
        };
        LookaheadTeam::new(r, 5, params).unwrap()
    });
    assert!(interrupted >= 1, "no decision interrupted");
}
