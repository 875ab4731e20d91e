//! Per-UAV knowledge and the radio against independent references: the `central` world itself
//! (a radio that reaches everyone at once must change nothing), beliefs recomputed from the
//! records each UAV holds (prior × likelihood columns, normalised), and seeds.
use proptest::prelude::*;

use super::*;
use crate::observation::{agent_layout, write_agent_observations, ObservationScratch};
use crate::policies::{ApfTeam, BaselineParams, InformativeGreedyTeam, TeamPolicy};
use crate::scenario::{CommunicationMode, GroundStationSpec, RelayMode};

/// Every live agent's observation, bit for bit.
fn live_observations(world: &World) -> Vec<u32> {
    let size = agent_layout(world.scenario()).size();
    let mut out = vec![0.0f32; size * world.num_uavs()];
    write_agent_observations(world, &mut ObservationScratch::default(), &mut out).unwrap();
    let alive = world.alive();
    out.chunks(size.max(1))
        .zip(&alive)
        .filter(|(_, &a)| a)
        .flat_map(|(row, _)| row.iter().map(|v| v.to_bits()))
        .collect()
}

/// A step as an observer sees it: the outcome, the live agents' observations, the team beliefs
/// and every UAV's rigid-body state.
fn observed(world: &World, outcome: &StepOutcome) -> (StepOutcome, Vec<u32>, Vec<String>) {
    let mut seen: Vec<String> = (0..world.num_targets())
        .map(|t| format!("{:?}", world.belief(t).unwrap()))
        .collect();
    seen.extend((0..world.num_uavs()).map(|j| format!("{:?}", world.uav_state(j).unwrap())));
    (outcome.clone(), live_observations(world), seen)
}

fn fly(
    world: &mut World,
    team: &mut dyn FnMut(&World, &mut [[f64; 4]]),
    steps: usize,
) -> Vec<(StepOutcome, Vec<u32>, Vec<String>)> {
    let mut actions = vec![[0.0; 4]; world.num_uavs()];
    let mut trace = Vec::new();
    while trace.len() < steps && !world.is_done() {
        team(world, &mut actions);
        let outcome = world.step(&actions).unwrap();
        trace.push(observed(world, &outcome));
    }
    trace
}

#[test]
fn a_radio_reaching_everyone_at_once_equals_the_central_station() {
    let cases: Vec<(Scenario, bool, u64, usize)> = vec![
        (
            Scenario::builtin("paper_heterogeneous").unwrap(),
            true,
            3,
            500,
        ),
        (Scenario::builtin("paper_wall").unwrap(), true, 5, 1200),
        (small_generated(7, 4), false, 1, 300),
    ];
    for (scenario, apf, seed, steps) in cases {
        let name = scenario.name.clone();
        let radio = with_radio(scenario.clone(), range(f64::INFINITY));
        let mut traces = Vec::new();
        for s in [scenario, radio] {
            let mut world = World::new(s).unwrap();
            world.reset(seed);
            let r = world.num_uavs();
            let mut apf_team = ApfTeam::new(r, seed);
            let mut greedy = InformativeGreedyTeam::new(r, BaselineParams::default()).unwrap();
            let mut team = |w: &World, a: &mut [[f64; 4]]| {
                if apf {
                    apf_team.act(w, a).unwrap()
                } else {
                    greedy.act(w, a).unwrap()
                }
            };
            traces.push(fly(&mut world, &mut team, steps));
            if world.has_own_knowledge() {
                for j in (0..r).filter(|&j| world.alive()[j]) {
                    for t in 0..world.num_targets() {
                        assert_eq!(world.uav_belief(j, t).unwrap(), world.belief(t).unwrap());
                    }
                }
                assert_eq!(world.disagreement(), 0.0);
            }
        }
        let measured = traces[0]
            .iter()
            .flat_map(|(o, _, _)| &o.events)
            .filter(|e| matches!(e, Event::Measurement { .. }))
            .count();
        assert!(measured > 0, "{name}: no measurement to compare");
        assert_eq!(traces[0], traces[1], "{name}");
    }
}

/// Two UAVs with the same precise sensor: UAV 0 hovers over a known target, UAV 1 starts 28 m
/// away. Sec. V-A's rule (per sensor model) zeroes the target for UAV 1 once UAV 0 has read it.
fn second_reader_scenario(mode: &str) -> Scenario {
    let text = format!(
        r#"
num_classes = 8
physics_dt = 0.005
decision_period = 0.1
max_steps = 400
[communication]
mode = "{mode}"
[planner]
value_zeroing = "per_sensor"
attraction_min_value = 0.0
escape_min_value = 0.0
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
[[uavs]]
position = [10.0, 10.0, 8.0]
dynamics = "kinematic"
sensor = {{ kind = "gaussian", sigma = 0.05 }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[uavs]]
position = [30.0, 30.0, 8.0]
dynamics = "kinematic"
sensor = {{ kind = "gaussian", sigma = 0.05 }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[targets]]
position = [10.0, 10.0, 0.5]
known = true
# Far from both and undiscovered: the team is not done while it is (the episode's end is
# judged on the team's knowledge).
[[targets]]
position = [38.0, 2.0, 0.5]
"#
    );
    Scenario::from_toml(&text).unwrap()
}

#[test]
fn without_links_the_second_uav_re_measures_what_the_first_resolved() {
    let mut results = Vec::new();
    for mode in ["central", "local"] {
        let mut world = World::new(second_reader_scenario(mode)).unwrap();
        world.reset(4);
        let mut team = ApfTeam::new(2, 4);
        let mut actions = vec![[0.0; 4]; 2];
        let mut resolved_at = None;
        while !world.is_done() {
            team.act(&world, &mut actions).unwrap();
            world.step(&actions).unwrap();
            if resolved_at.is_none() && world.measured_by(0, 0).unwrap() {
                resolved_at = Some(world.steps());
                // The premise: UAV 0's reading resolved the target for the team.
                assert!(world.entropy(0).unwrap() <= 0.1, "{mode}");
                // UAV 1 learns nothing of it without a link.
                let own = world.uav_entropy(1, 0).unwrap();
                let prior = world.fixed.initial_beliefs.entropy(0);
                if mode == "local" {
                    assert_eq!(own, prior);
                } else {
                    assert_eq!(own, world.entropy(0).unwrap());
                }
            }
        }
        assert!(resolved_at.is_some(), "{mode}: UAV 0 never read the target");
        results.push((
            world.measured_by(1, 0).unwrap(),
            world.redundant_measurements(),
        ));
    }
    assert_eq!(results[0], (false, 0), "central: UAV 1 stays away");
    assert_eq!(results[1], (true, 1), "local: UAV 1 re-measures");
}

#[test]
fn a_record_delivered_twice_changes_nothing() {
    let scenario = with_radio(small_generated(3, 3), |c| {
        c.mode = CommunicationMode::Range;
        c.radius = 12.0;
        c.latency_steps = 3;
    });
    let mut world = World::new(scenario).unwrap();
    world.reset(2);
    let mut team = ApfTeam::new(3, 2);
    let mut actions = vec![[0.0; 4]; 3];
    while world.records(0).unwrap().len() < 2 && !world.is_done() {
        team.act(&world, &mut actions).unwrap();
        world.step(&actions).unwrap();
    }
    assert!(
        world.records(0).unwrap().len() >= 2,
        "UAV 0 took no records"
    );
    // Node 2 is offered UAV 0's records only (it stays short of the union: its own copy).
    let offered = {
        let mut clock = world.vector_clock(2).unwrap();
        clock[0] = world.records(0).unwrap().len() as u32;
        clock
    };
    let first = world.catch_up(2, &offered).unwrap();
    let after_once = (world.snapshot().unwrap(), world.vector_clock(2));
    assert_eq!(world.catch_up(2, &offered).unwrap(), 0);
    // And an older offer (a late duplicate of a past message) adds nothing either.
    let stale = vec![1, 0, 0];
    assert_eq!(world.catch_up(2, &stale).unwrap(), 0);
    assert_eq!(
        (world.snapshot().unwrap(), world.vector_clock(2)),
        after_once
    );
    assert!(first > 0, "node 2 was offered nothing it lacked");
}

/// Node `uav`'s belief of every target recomputed from the records it holds: the prior times
/// the likelihood column of each held reading, normalised (eq. (4), applied by hand).
fn belief_from_held_records(world: &World, uav: usize) -> Vec<Vec<f64>> {
    let clock = world.vector_clock(uav).unwrap();
    let compiled = &world.fixed.compiled;
    let mut beliefs: Vec<Vec<f64>> = (0..world.num_targets())
        .map(|t| {
            world
                .fixed
                .initial_beliefs
                .belief(t)
                .probabilities()
                .to_vec()
        })
        .collect();
    for (origin, &held) in clock.iter().enumerate() {
        let sensor = &compiled.sensors[compiled.uav_sensor[origin]];
        for record in &world.records(origin).unwrap()[..held as usize] {
            if let Record::Measurement { target, reading } = *record {
                let column = sensor.column(reading as usize);
                let b = &mut beliefs[target as usize];
                b.iter_mut().zip(column).for_each(|(p, l)| *p *= l);
                let total: f64 = b.iter().sum();
                b.iter_mut().for_each(|p| *p /= total);
            }
        }
    }
    beliefs
}

fn assert_beliefs_match(world: &World, uav: usize, expected: &[Vec<f64>], context: &str) {
    for (t, want) in expected.iter().enumerate() {
        let got = world.uav_belief(uav, t).unwrap().probabilities();
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-9,
                "{context}: uav_{uav} target {t} class {k}: {g} vs {w}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    /// Whatever the radio does (range, drops, latency, relay, a station, or no radio), each
    /// UAV's belief is the prior times the likelihoods of exactly the records it holds, its
    /// discoveries are those records', and after a full sync every UAV's belief is the union's.
    #[test]
    fn beliefs_are_the_records_held(
        seed in 0u64..1000,
        local in proptest::bool::weighted(0.2),
        radius in prop_oneof![Just(6.0), Just(15.0), Just(40.0), Just(f64::INFINITY)],
        drop in prop_oneof![Just(0.0), Just(0.3)],
        latency in 0u32..4,
        hop in proptest::bool::ANY,
        station in proptest::bool::ANY,
    ) {
        let scenario = with_radio(small_generated(seed, 3), |c| {
            if local {
                c.mode = CommunicationMode::Local;
                return;
            }
            c.mode = CommunicationMode::Range;
            c.radius = radius;
            c.drop_probability = drop;
            c.latency_steps = latency;
            c.relay = if hop { RelayMode::Hop } else { RelayMode::Component };
            c.ground_station = station.then_some(GroundStationSpec {
                position: [50.0, 50.0, 5.0],
                radius: 30.0,
            });
        });
        let mut world = World::new(scenario).unwrap();
        world.reset(seed);
        let mut team = ApfTeam::new(3, seed);
        let mut actions = vec![[0.0; 4]; 3];
        for step in 0..120 {
            if world.is_done() {
                break;
            }
            team.act(&world, &mut actions).unwrap();
            world.step(&actions).unwrap();
            for uav in 0..3 {
                let context = format!("step {step}");
                assert_beliefs_match(&world, uav, &belief_from_held_records(&world, uav), &context);
                let clock = world.vector_clock(uav).unwrap();
                for t in 0..world.num_targets() {
                    let found = (0..3).any(|k| {
                        world.records(k).unwrap()[..clock[k] as usize]
                            .contains(&Record::TargetFound(t as u32))
                    });
                    let apriori = world.scenario().targets[t].known;
                    prop_assert_eq!(world.uav_knows_target(uav, t).unwrap(), found || apriori);
                }
            }
        }
        let everything: Vec<u32> = (0..3).map(|k| world.records(k).unwrap().len() as u32).collect();
        for uav in 0..3 {
            world.catch_up(uav, &everything).unwrap();
        }
        world.refresh_own_beliefs().unwrap();
        let union: Vec<Vec<f64>> = (0..world.num_targets())
            .map(|t| world.belief(t).unwrap().probabilities().to_vec())
            .collect();
        for uav in 0..3 {
            assert_beliefs_match(&world, uav, &union, "after a full sync");
        }
        prop_assert!(world.disagreement() <= 1e-12);
    }
}

type Links = Vec<(usize, usize)>;
/// A step's links, traffic and snapshot.
type Traced = (Links, CommunicationStats, Vec<u8>);

#[test]
fn drops_and_latency_are_reproducible_from_the_seed() {
    let scenario = with_radio(small_generated(5, 4), |c| {
        c.mode = CommunicationMode::Range;
        c.radius = 60.0;
        c.drop_probability = 0.3;
        c.latency_steps = 5;
    });
    let run = |seed: u64| {
        let mut world = World::new(scenario.clone()).unwrap();
        world.reset(seed);
        let mut team = ApfTeam::new(4, 1);
        let mut actions = vec![[0.0; 4]; 4];
        let mut seen = Vec::new();
        for _ in 0..400 {
            if world.is_done() {
                break;
            }
            team.act(&world, &mut actions).unwrap();
            world.step(&actions).unwrap();
            seen.push((
                world.links(),
                world.communication_stats(),
                world.snapshot().unwrap(),
            ));
        }
        seen
    };
    let first = run(8);
    assert_eq!(first, run(8));
    let last = &first.last().unwrap().1;
    assert!(
        last.links_dropped > 0 && last.records_lost > 0,
        "no drop cost a record: {last:?}"
    );
    let other = run(9);
    let links =
        |trace: &[Traced]| -> Vec<Links> { trace.iter().map(|(l, _, _)| l.clone()).collect() };
    assert_ne!(
        links(&first),
        links(&other),
        "another seed drops other links"
    );
}

/// Three hovering UAVs in a row 10 m apart, radius 12 m: 0–1 and 1–2 are linked, 0–2 not.
fn chain(relay: RelayMode, line_of_sight: bool, wall: bool) -> World {
    let wall_block = if wall {
        "[[obstacles]]\nposition = [15.0, 20.0, 10.0]\nshape = { kind = \"cuboid\", half_extents = [0.5, 5.0, 10.0] }\n"
    } else {
        ""
    };
    let relay = match relay {
        RelayMode::Hop => "hop",
        RelayMode::Component => "component",
    };
    let text = format!(
        r#"
[communication]
mode = "range"
radius = 12.0
relay = "{relay}"
line_of_sight = {line_of_sight}
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
[[uavs]]
position = [10.0, 20.0, 8.0]
dynamics = "kinematic"
[[uavs]]
position = [20.0, 20.0, 8.0]
dynamics = "kinematic"
[[uavs]]
position = [30.0, 20.0, 8.0]
dynamics = "kinematic"
[[targets]]
position = [10.0, 35.0, 0.5]
known = true
{wall_block}
"#
    );
    let mut world = World::new(Scenario::from_toml(&text).unwrap()).unwrap();
    world.reset(0);
    world
}

#[test]
fn hop_relay_moves_one_hop_per_step_and_component_relay_the_whole_chain() {
    // Component relay floods a record taken during a step to the whole component at once.
    for (relay, steps_to_reach_2) in [(RelayMode::Component, 0), (RelayMode::Hop, 2)] {
        let mut world = chain(relay, false, false);
        assert_eq!(world.links(), vec![(0, 1), (1, 2)]);
        world.take_reading(0, 0, 0).unwrap();
        let mut steps = 0;
        while world.vector_clock(2).unwrap()[0] == 0 {
            world.step(&[[0.0; 4]; 3]).unwrap();
            steps += 1;
            assert!(steps <= 3, "{relay:?}: the record never reached UAV 2");
        }
        assert_eq!(steps, steps_to_reach_2, "{relay:?}");
    }
}

#[test]
fn an_obstacle_cuts_a_line_of_sight_link() {
    assert_eq!(
        chain(RelayMode::Component, true, true).links(),
        vec![(1, 2)]
    );
    assert_eq!(
        chain(RelayMode::Component, false, true).links(),
        vec![(0, 1), (1, 2)]
    );
}

#[test]
fn latency_delivers_exactly_that_many_steps_later() {
    let mut world = World::new(with_radio(small_generated(2, 2), |c| {
        c.mode = CommunicationMode::Range;
        c.radius = f64::INFINITY;
        c.latency_steps = 4;
    }))
    .unwrap();
    world.reset(0);
    world.take_reading(0, 0, 0).unwrap();
    let mut arrived = None;
    for step in 1..=6u64 {
        world.step(&[[0.0; 4]; 2]).unwrap();
        if arrived.is_none() && world.vector_clock(1).unwrap()[0] == 1 {
            arrived = Some(step);
        }
    }
    // Sent at the end of step 1, it arrives at the end of step 1 + 4.
    assert_eq!(arrived, Some(5));
}
