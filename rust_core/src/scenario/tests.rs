//! Scenario loading, validation and round trips against hand-written expectations.
use super::*;

fn with(base: &str, extra: &str) -> String {
    format!("{base}\n{extra}")
}

const MINIMAL: &str = r#"
[[uavs]]
position = [10.0, 10.0, 5.0]
"#;

fn error_of(text: &str) -> (String, String) {
    match Scenario::from_toml(text) {
        Err(crate::Error::Scenario { path, message }) => (path, message),
        other => panic!("expected a scenario error, got {other:?}"),
    }
}

#[test]
fn every_builtin_loads_validates_and_round_trips() {
    for (name, _) in BUILTIN_SCENARIOS {
        let scenario = Scenario::builtin(name).unwrap();
        assert_eq!(scenario.name, name);
        let again = Scenario::from_toml(&scenario.to_toml().unwrap()).unwrap();
        assert_eq!(again, scenario, "{name} changed in the TOML round trip");
    }
}

#[test]
fn builtins_match_the_paper_setups() {
    let single = Scenario::builtin("paper_single").unwrap();
    assert_eq!(single.uavs.len(), 1);
    assert_eq!(single.targets.len(), 10);
    assert_eq!(single.num_classes, 256);
    assert_eq!(single.uavs[0].sensor, SensorSpec::Gaussian { sigma: 5.0 });
    assert!(single
        .obstacles
        .iter()
        .any(|o| o.motion == MotionSpec::Static));
    assert!(single
        .obstacles
        .iter()
        .any(|o| o.motion != MotionSpec::Static));
    let het = Scenario::builtin("paper_heterogeneous").unwrap();
    assert_eq!(het.uavs[0].sensor, SensorSpec::Gaussian { sigma: 5.0 });
    assert_eq!(
        het.uavs[1].sensor,
        SensorSpec::RangeLimited {
            lo: 5,
            hi: 25,
            sigma: 0.1,
            outside: OutsideRangeSpec::Confined
        }
    );
    assert_eq!(het.targets[0].true_class, Some(19));
    let wall = Scenario::builtin("paper_wall").unwrap();
    assert_eq!(wall.targets.len(), 1);
    // UAVs on the low-x side of the wall at x = 30, the target on the other.
    assert!(wall.uavs.iter().all(|u| u.position[0] < 29.0));
    assert!(wall.targets[0].position[0] > 31.0);
}

#[test]
fn defaults_fill_a_minimal_file() {
    let s = Scenario::from_toml(MINIMAL).unwrap();
    assert_eq!(s.decision_period, 0.1);
    assert_eq!(s.num_classes, 256);
    assert_eq!(s.uavs[0].body_radius, 0.25);
    assert_eq!(s.planner, PlannerParams::default());
}

#[test]
fn unknown_fields_are_rejected_with_their_path() {
    let (path, message) = error_of(&with(
        MINIMAL,
        "sensor = { kind = \"gaussian\", sigma = 5.0, sigmaa = 1.0 }",
    ));
    assert_eq!(path, "uavs[0].sensor");
    assert!(message.contains("sigmaa"), "{message}");
    let (path, message) = error_of(&with("dwell = 1.0", MINIMAL));
    assert_eq!(path, "dwell");
    assert!(message.contains("dwell"), "{message}");
    let (path, message) = error_of(&with(MINIMAL, "[uavs.limits]\nbogus = 1"));
    assert!(path.starts_with("uavs[0].limits"), "{path}");
    assert!(message.contains("bogus"), "{message}");
}

#[test]
fn negative_sigma_names_the_field() {
    let (path, _) = error_of(&with(
        MINIMAL,
        "sensor = { kind = \"gaussian\", sigma = -1.0 }",
    ));
    assert_eq!(path, "uavs[0].sensor.sigma");
}

#[test]
fn lo_above_hi_names_the_field() {
    let (path, _) = error_of(&with(
        MINIMAL,
        "sensor = { kind = \"range_limited\", lo = 30, hi = 5, sigma = 0.1 }",
    ));
    assert!(
        path == "uavs[0].sensor.hi" || path == "uavs[0].sensor.lo",
        "{path}"
    );
}

#[test]
fn table_rows_not_summing_to_one_name_the_row() {
    let text = r#"
num_classes = 2
[[uavs]]
position = [10.0, 10.0, 5.0]
sensor = { kind = "table", matrix = [[0.9, 0.1], [0.5, 0.4]] }
"#;
    let (path, _) = error_of(text);
    assert_eq!(path, "uavs[0].sensor.matrix[1]");
}

#[test]
fn class_count_mismatches_name_the_field() {
    let text = r#"
num_classes = 3
[[uavs]]
position = [10.0, 10.0, 5.0]
sensor = { kind = "table", matrix = [[0.9, 0.1], [0.5, 0.5]] }
"#;
    assert_eq!(error_of(text).0, "uavs[0].sensor.matrix");
    let text = with(
        MINIMAL,
        "[[targets]]\nposition = [20.0, 20.0, 0.5]\nprior = [0.5, 0.5]",
    );
    assert_eq!(error_of(&text).0, "targets[0].prior");
}

#[test]
fn objects_outside_the_workspace_or_in_collision_are_rejected() {
    let text = with(MINIMAL, "[[targets]]\nposition = [200.0, 20.0, 0.5]");
    assert_eq!(error_of(&text).0, "targets[0].position");
    let text = with(MINIMAL, "[[obstacles]]\nposition = [10.0, 10.0, 5.0]");
    assert_eq!(error_of(&text).0, "uavs[0].position");
    let text = r#"
[[uavs]]
position = [10.0, 10.0, 5.0]
[[uavs]]
position = [10.3, 10.0, 5.0]
"#;
    assert_eq!(error_of(text).0, "uavs[1].position");
    // A UAV below its own radius is on the ground.
    let text = "[[uavs]]\nposition = [10.0, 10.0, 0.1]";
    assert_eq!(error_of(text).0, "uavs[0].position");
}

#[test]
fn decision_period_must_be_a_multiple_of_physics_dt() {
    let text = with("physics_dt = 0.03", MINIMAL);
    assert_eq!(error_of(&text).0, "physics_dt");
}

#[test]
fn overrides_merge_by_table_and_by_dotted_key() {
    let mut overrides = toml::Table::new();
    overrides.insert("dwell_time".into(), toml::Value::Float(1.5));
    overrides.insert("planner.eta1".into(), toml::Value::Float(2.0));
    let mut planner = toml::Table::new();
    planner.insert("d0".into(), toml::Value::Float(7.0));
    overrides.insert("planner".into(), toml::Value::Table(planner));
    let s = Scenario::from_toml_with(MINIMAL, overrides).unwrap();
    assert_eq!(s.dwell_time, 1.5);
    assert_eq!(s.planner.eta1, 2.0);
    assert_eq!(s.planner.d0, 7.0);
    // Untouched planner fields keep their defaults.
    assert_eq!(s.planner.eta2, PlannerParams::default().eta2);
}

#[test]
fn generator_is_deterministic_collision_free_and_mixes_sensors() {
    let spec = GeneratorSpec {
        num_uavs: 6,
        precise_fraction: 0.5,
        seed: 3,
        ..GeneratorSpec::default()
    };
    let a = generate(&spec).unwrap();
    let b = generate(&spec).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.uavs.len(), 6);
    assert_eq!(a.targets.len(), 10);
    assert_eq!(a.obstacles.len(), 24);
    let precise = a
        .uavs
        .iter()
        .filter(|u| matches!(u.sensor, SensorSpec::RangeLimited { .. }))
        .count();
    assert_eq!(precise, 3);
    let c = generate(&GeneratorSpec { seed: 4, ..spec }).unwrap();
    assert_ne!(a.targets, c.targets);
    // `generate` validated it, which checks no UAV/target starts inside an obstacle; check again
    // from the TOML text, which is what a user would save.
    Scenario::from_toml(&a.to_toml().unwrap()).unwrap();
}

#[test]
fn generator_reports_impossible_requests() {
    let spec = GeneratorSpec {
        num_static_obstacles: 5000,
        ..GeneratorSpec::default()
    };
    assert!(generate(&spec).is_err());
}

#[test]
fn thrust_torque_needs_full_dynamics() {
    let text = "[[uavs]]\nposition = [10.0, 10.0, 5.0]\ncommand = \"thrust_torque\"\ndynamics = \"kinematic\"";
    assert_eq!(error_of(text).0, "uavs[0].command");
}

#[test]
fn generated_objects_never_touch_each_other() {
    use parry3d_f64::query::intersection_test;
    for seed in 0..6 {
        let spec = GeneratorSpec {
            num_static_obstacles: 40,
            num_targets: 20,
            seed,
            ..GeneratorSpec::default()
        };
        let s = generate(&spec).unwrap();
        // Every UAV body, target and obstacle, placed where the scenario says.
        let mut placed = Vec::new();
        for u in &s.uavs {
            placed.push((
                crate::geometry::Geometry::ball(u.body_radius, Default::default()).unwrap(),
                u.position,
                u.yaw,
            ));
        }
        for t in &s.targets {
            placed.push((t.shape.geometry().unwrap(), t.position, t.yaw));
        }
        for o in &s.obstacles {
            placed.push((o.shape.geometry().unwrap(), o.position, o.yaw));
        }
        for i in 0..placed.len() {
            for j in 0..i {
                let (a, pa, ya) = &placed[i];
                let (b, pb, yb) = &placed[j];
                let (pose_a, pose_b) = (
                    crate::geometry::pose_at(*pa, *ya),
                    crate::geometry::pose_at(*pb, *yb),
                );
                let touching =
                    intersection_test(&a.placed(&pose_a), a.shape(), &b.placed(&pose_b), b.shape())
                        .unwrap();
                assert!(!touching, "seed {seed}: objects {i} and {j} touch");
            }
        }
    }
}

/// Clutter: `target_clutter` obstacles per target, each centred within `clutter_distance` of its
/// target (the generator places them target by target, after the free ones), all standing on
/// the ground; obstacles as tall as the workspace reach its top (the ceiling).
#[test]
fn clutter_surrounds_each_target_and_tall_obstacles_reach_the_ceiling() {
    let spec = GeneratorSpec {
        num_uavs: 2,
        num_targets: 5,
        num_static_obstacles: 3,
        num_moving_obstacles: 1,
        workspace_size: [80.0, 80.0, 25.0],
        obstacle_height: [25.0, 25.0],
        target_clutter: 2,
        clutter_distance: [4.0, 9.0],
        seed: 7,
        ..GeneratorSpec::default()
    };
    let s = generate(&spec).unwrap();
    assert_eq!(s.obstacles.len(), 3 + 5 * 2 + 1);
    for (k, target) in s.targets.iter().enumerate() {
        for o in &s.obstacles[3 + 2 * k..3 + 2 * k + 2] {
            let (dx, dy) = (
                o.position[0] - target.position[0],
                o.position[1] - target.position[1],
            );
            let d = (dx * dx + dy * dy).sqrt();
            assert!((4.0 - 1e-9..=9.0 + 1e-9).contains(&d), "target {k}: {d} m");
        }
    }
    for o in &s.obstacles[..13] {
        assert!((o.position[2] - 12.5).abs() < 1e-12, "{:?}", o.position);
    }
    // Without clutter, the same seed gives the same layout as a spec that never had the field.
    let plain = GeneratorSpec {
        target_clutter: 0,
        ..spec.clone()
    };
    let again: GeneratorSpec = toml::from_str(
        "num_uavs = 2\nnum_targets = 5\nnum_static_obstacles = 3\nnum_moving_obstacles = 1\n\
         workspace_size = [80.0, 80.0, 25.0]\nobstacle_height = [25.0, 25.0]\nseed = 7",
    )
    .unwrap();
    assert_eq!(generate(&plain).unwrap(), generate(&again).unwrap());
    let too_far = GeneratorSpec {
        clutter_distance: [9.0, 4.0],
        ..spec
    };
    let err = generate(&too_far).unwrap_err().to_string();
    assert!(err.contains("clutter_distance"), "{err}");
}

#[test]
fn command_limits_above_the_airframe_are_refused_by_validation() {
    // Found by the fuzz test: the world refused these limits after validation had accepted them.
    let (path, message) = error_of(&with(MINIMAL, "airframe = { max_torque = 0.004 }"));
    assert_eq!(path, "uavs[0].limits.max_torque");
    assert!(message.contains("exceeds the airframe"), "{message}");
    let text = with(
        MINIMAL,
        "airframe = { max_torque = 0.004 }\nlimits = { max_torque = 0.004 }",
    );
    Scenario::from_toml(&text).expect("limits within the airframe's validate");
}
