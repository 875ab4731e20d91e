//! Property-based fuzzing of the engine's input paths: the scenario parser, the step
//! API and belief updates. proptest runs each case under `catch_unwind`, so a panic fails the
//! property; every property also checks the result (finite outputs, unchanged state after an
//! error, a PMF after an update). `PROPTEST_CASES` raises the count for longer local runs.
use proptest::prelude::*;
use rust_core::info::{Belief, SensorModel};
use rust_core::scenario::{Scenario, BUILTIN_SCENARIOS};
use rust_core::world::World;
use toml::{Table, Value};

fn builtin(name: &str) -> Scenario {
    let text = BUILTIN_SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .expect("the fuzzed scenarios are built-ins")
        .1;
    Scenario::from_toml(text).expect("a built-in scenario parses")
}

fn hostile_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        prop::num::f64::ANY.prop_map(Value::Float),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(1e308),
            Just(-1e-300),
            Just(0.0)
        ]
        .prop_map(Value::Float),
        any::<i64>().prop_map(Value::Integer),
        (0i64..8).prop_map(Value::Integer),
        any::<bool>().prop_map(Value::Boolean),
        prop_oneof![
            Just("static"),
            Just("gaussian"),
            Just("accel"),
            Just(""),
            Just("18446744073709551615")
        ]
        .prop_map(|s| Value::String(s.into())),
    ];
    leaf.prop_recursive(3, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..3)
                .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

/// Every (path, value) of the scenario's TOML tree: the places a user can write into.
fn leaf_paths(value: &Value, path: Vec<String>, out: &mut Vec<Vec<String>>) {
    match value {
        Value::Table(table) => {
            for (key, child) in table {
                let mut p = path.clone();
                p.push(key.clone());
                leaf_paths(child, p, out);
            }
            out.push(path);
        }
        _ => out.push(path),
    }
}

fn set(table: &mut Table, path: &[String], value: Value) {
    let Some((last, parents)) = path.split_last() else {
        return;
    };
    let mut current = table;
    for key in parents {
        match current.get_mut(key) {
            Some(Value::Table(t)) => current = t,
            _ => return,
        }
    }
    current.insert(last.clone(), value);
}

fn uav_table(scenario: &Scenario) -> Table {
    // uavs[0] as a table, so edits reach the per-UAV fields (airframe, sensor, fov, limits).
    let table = scenario
        .to_table()
        .expect("a scenario serialises to a table");
    match table.get("uavs") {
        Some(Value::Array(items)) => items[0].as_table().expect("uavs holds tables").clone(),
        _ => unreachable!(),
    }
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Any value written at any field of a scenario (top level or uavs[0]) gives Ok or a
    /// Scenario error, never a panic; an accepted scenario runs with finite outputs.
    #[test]
    fn scenario_parser_never_panics(edits in prop::collection::vec((any::<prop::sample::Index>(), hostile_value(), any::<bool>()), 1..4), actions in prop::collection::vec(-1.0f64..1.0, 8)) {
        let base = builtin("paper_single");
        let mut top = base.to_table().unwrap();
        let mut uav = uav_table(&base);
        let (mut top_paths, mut uav_paths) = (Vec::new(), Vec::new());
        leaf_paths(&Value::Table(top.clone()), vec![], &mut top_paths);
        leaf_paths(&Value::Table(uav.clone()), vec![], &mut uav_paths);
        for (index, value, in_uav) in edits {
            if in_uav {
                let path = index.get(&uav_paths).clone();
                set(&mut uav, &path, value);
            } else {
                let path = index.get(&top_paths).clone();
                set(&mut top, &path, value);
            }
        }
        top.insert("uavs".into(), Value::Array(vec![Value::Table(uav)]));
        if let Ok(scenario) = Scenario::from_table(top) {
            let mut world = World::new(scenario).unwrap();
            world.reset(1);
            for _ in 0..3 {
                if world.is_done() { break; }
                let rows: Vec<[f64; 4]> = (0..world.num_uavs()).map(|j| {
                    let a = &actions[(4 * j) % 8..];
                    [a[0], a[1], a[2], a[3]]
                }).collect();
                let outcome = world.step(&rows).unwrap();
                prop_assert!(finite(&outcome.information_gain) && finite(&outcome.distance_flown) && finite(&outcome.thrust_impulse));
                for j in 0..world.num_uavs() {
                    prop_assert!(finite(&world.configuration(j).unwrap()));
                }
            }
        }
    }

    /// Any action values (NaN, inf, huge) either step the world with finite results or fail
    /// with the world exactly as it was.
    #[test]
    fn step_api_is_atomic(values in prop::collection::vec(prop_oneof![prop::num::f64::ANY, -1.0f64..1.0, Just(f64::NAN)], 8), count in 0usize..4, steps in 1usize..6) {
        let mut world = World::new(builtin("paper_heterogeneous")).unwrap();
        world.reset(7);
        for _ in 0..steps {
            if world.is_done() { break; }
            let rows: Vec<[f64; 4]> = (0..count).map(|j| {
                let a = &values[(4 * j) % 8..];
                [a[0], a[1], a[2], a[3]]
            }).collect();
            let before: Vec<[f64; 4]> = (0..world.num_uavs()).map(|j| world.configuration(j).unwrap()).collect();
            let (steps_before, time_before) = (world.steps(), world.time());
            match world.step(&rows) {
                Ok(outcome) => {
                    prop_assert!(finite(&outcome.distance_flown) && finite(&outcome.information_gain));
                    prop_assert!(finite(&[world.total_entropy()]));
                }
                Err(_) => {
                    let after: Vec<[f64; 4]> = (0..world.num_uavs()).map(|j| world.configuration(j).unwrap()).collect();
                    prop_assert_eq!(before, after);
                    prop_assert_eq!((steps_before, time_before), (world.steps(), world.time()));
                }
            }
        }
    }

    /// Bayes updates from any valid prior and table sensor: a PMF equal to the log-space
    /// posterior, or (only when no class has both p > 0 and l > 0) an error leaving the belief.
    #[test]
    fn belief_updates_stay_pmfs(log_prior in prop::collection::vec(-700.0f64..0.0, 2..6), log_l in prop::collection::vec(-700.0f64..0.0, 2..6), zero in any::<prop::sample::Index>()) {
        let k = log_prior.len().min(log_l.len());
        let mut prior: Vec<f64> = log_prior[..k].iter().map(|v| v.exp()).collect();
        let total: f64 = prior.iter().sum();
        prior.iter_mut().for_each(|p| *p /= total);
        let mut likelihood: Vec<f64> = log_l[..k].iter().map(|v| v.exp()).collect();
        likelihood[zero.index(k)] = 0.0;
        // Column 0 is `likelihood`, column 1 the rest of each row's mass.
        let rows: Vec<Vec<f64>> = likelihood.iter().map(|&l| vec![l, 1.0 - l]).collect();
        let sensor = SensorModel::table(&rows).unwrap();
        let Ok(mut belief) = Belief::from_prior(&prior) else { return Ok(()) };
        let start = belief.probabilities().to_vec();
        match belief.bayes_update(0, &sensor) {
            Ok(()) => {
                let p = belief.probabilities();
                prop_assert!(p.iter().all(|v| v.is_finite() && *v >= 0.0));
                prop_assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                // Reference: the posterior in log space.
                let logs: Vec<f64> = start.iter().zip(&likelihood).map(|(p, l)| if *p > 0.0 && *l > 0.0 { p.ln() + l.ln() } else { f64::NEG_INFINITY }).collect();
                let peak = logs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let weights: Vec<f64> = logs.iter().map(|v| (v - peak).exp()).collect();
                let sum: f64 = weights.iter().sum();
                for (got, w) in p.iter().zip(&weights) {
                    prop_assert!((got - w / sum).abs() <= 1e-9 * (w / sum).max(1e-300) + 1e-12, "{} vs {}", got, w / sum);
                }
            }
            Err(_) => {
                prop_assert!(start.iter().zip(&likelihood).all(|(p, l)| *p == 0.0 || *l == 0.0));
                prop_assert_eq!(belief.probabilities(), &start[..]);
            }
        }
    }
}
