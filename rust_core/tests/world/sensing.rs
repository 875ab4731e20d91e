//! Dwell, measurement, shared beliefs and discovery.
use super::*;
use rust_core::info::Belief;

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
    let wide = rust_core::info::SensorModel::gaussian(5.0, 256).unwrap();
    let precise = rust_core::info::SensorModel::range_limited(
        5,
        25,
        0.1,
        256,
        rust_core::info::OutsideRange::Confined,
    )
    .unwrap();
    let fresh = |t: usize, s: &rust_core::info::SensorModel| {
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
