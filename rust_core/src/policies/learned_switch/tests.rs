//! The learned switch rule against the informative greedy: the same with no predicted gain, and
//! away from it exactly where the predicted gain beats the margin.
use super::*;
use crate::policies::lookahead::tests::{play, scenario};
use crate::policies::{InformativeGreedyTeam, TeamPolicy};
use crate::world::World;

/// A network predicting `gain` for every candidate.
fn constant(gain: f64) -> SwitchNetwork {
    SwitchNetwork {
        output_bias: gain,
        ..SwitchNetwork::default()
    }
}

fn played(params: LearnedSwitchParams) -> (Vec<Vec<[f64; 4]>>, LearnedSwitchStats) {
    let mut world = World::new(scenario()).unwrap();
    world.reset(3);
    let mut team = LearnedSwitchTeam::new(4, params).unwrap();
    team.reset(3);
    (play(&mut world, &mut team, 400, |_| false), team.stats())
}

fn greedy() -> Vec<Vec<[f64; 4]>> {
    let mut world = World::new(scenario()).unwrap();
    world.reset(3);
    let mut team = InformativeGreedyTeam::new(4, Default::default()).unwrap();
    play(&mut world, &mut team, 400, |_| false)
}

#[test]
fn no_predicted_gain_is_the_informative_greedy_action_for_action() {
    let theirs = greedy();
    assert!(theirs.len() > 100, "a long episode");
    for candidates in [1, 2, 4] {
        let params = LearnedSwitchParams {
            candidates,
            ..LearnedSwitchParams::default()
        };
        let (ours, stats) = played(params);
        assert_eq!(ours, theirs, "candidates {candidates}");
        assert_eq!(stats.switches, 0);
        assert_eq!(stats.choices > 0, candidates > 1, "{stats:?}");
    }
}

#[test]
fn it_switches_exactly_where_the_predicted_gain_beats_the_margin() {
    let theirs = greedy();
    let always = LearnedSwitchParams {
        network: constant(1.0),
        ..LearnedSwitchParams::default()
    };
    let (ours, stats) = played(always.clone());
    assert!(
        stats.choices > 0 && stats.switches == stats.choices,
        "{stats:?}"
    );
    assert_ne!(
        ours, theirs,
        "every choice switched, yet the greedy's flight"
    );
    // The same gain under a higher margin: never.
    let (held, held_stats) = played(LearnedSwitchParams {
        margin: 1.5,
        ..always
    });
    assert_eq!(held, theirs);
    assert_eq!(held_stats.switches, 0);
}

#[test]
fn bad_parameters_name_the_field() {
    let refused =
        |params: LearnedSwitchParams| LearnedSwitchTeam::new(4, params).unwrap_err().to_string();
    let base = LearnedSwitchParams::default;
    assert!(refused(LearnedSwitchParams {
        candidates: 0,
        ..base()
    })
    .contains("candidates"));
    assert!(refused(LearnedSwitchParams {
        margin: f64::NAN,
        ..base()
    })
    .contains("margin"));
    assert!(refused(LearnedSwitchParams {
        distance_budget: -1.0,
        ..base()
    })
    .contains("distance_budget"));
    let mut network = constant(0.0);
    network.input_scale[7] = f64::INFINITY;
    assert!(refused(LearnedSwitchParams { network, ..base() }).contains("network.input_scale[7]"));
    let mut params = base();
    params.base.cell_size = 0.0;
    assert!(refused(params).contains("base.cell_size"));
}
