//! Observations against hand-computed values of small worlds.
use rust_core::observation::*;
use rust_core::scenario::Scenario;
use rust_core::world::World;

const SCENARIO: &str = r#"
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 30.0, 20.0]

[[uavs]]
position = [10.0, 10.0, 8.0]
dynamics = "kinematic"
detection_range = 15.0
body_radius = 0.25

[[uavs]]
position = [13.0, 14.0, 8.0]
dynamics = "kinematic"

[[targets]]
position = [20.0, 10.0, 0.5]

[[targets]]
position = [30.0, 25.0, 0.5]
known = false

[[obstacles]]
position = [10.0, 16.0, 5.0]
shape = { kind = "cuboid", half_extents = [2.0, 1.0, 5.0] }
"#;

fn observe(world: &World, uav: usize) -> (ObservationLayout, Vec<f32>) {
    let layout = agent_layout(world.scenario());
    let mut out = vec![f32::NAN; layout.size()];
    write_agent_observation(world, uav, &mut ObservationScratch::default(), &mut out)
        .expect("the test's inputs are valid");
    (layout, out)
}

fn get<'a>(layout: &ObservationLayout, values: &'a [f32], name: &str) -> &'a [f32] {
    let f = layout
        .field(name)
        .unwrap_or_else(|| panic!("no field {name}"));
    &values[f.offset..f.offset + f.len]
}

fn close(got: &[f32], want: &[f64]) {
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert!((f64::from(*g) - w).abs() < 1e-6, "{got:?} vs {want:?}");
    }
}

#[test]
fn layout_is_contiguous_and_named() {
    let scenario = Scenario::from_toml(SCENARIO).unwrap();
    let layout = agent_layout(&scenario);
    let mut next = 0;
    for f in layout.fields() {
        assert_eq!(f.offset, next, "{}", f.name);
        next += f.len;
    }
    assert_eq!(next, layout.size());
    // own (10) + 2 targets × 8 + 4 obstacles × 5 + 3 UAVs × 7
    assert_eq!(layout.size(), 10 + 16 + 20 + 21);
    assert!(layout.field("targets[1].entropy").is_some());
    assert_eq!(layout.low().len(), layout.size());
}

#[test]
fn values_match_hand_computed_geometry() {
    let mut world = World::new(Scenario::from_toml(SCENARIO).unwrap()).unwrap();
    world.reset(0);
    let (layout, obs) = observe(&world, 0);
    // Own position relative to the workspace centre (20, 15, 10), by the half-size (20, 15, 10).
    close(
        get(&layout, &obs, "own.position"),
        &[-0.5, -5.0 / 15.0, -0.2],
    );
    close(get(&layout, &obs, "own.yaw"), &[0.0, 1.0]);
    close(get(&layout, &obs, "own.alive"), &[1.0]);
    let diagonal = (40.0f64 * 40.0 + 30.0 * 30.0 + 20.0 * 20.0).sqrt();
    close(
        get(&layout, &obs, "targets[0].relative_position"),
        &[10.0 / diagonal, 0.0, -7.5 / diagonal],
    );
    close(get(&layout, &obs, "targets[0].entropy"), &[1.0]);
    close(get(&layout, &obs, "targets[0].mask"), &[1.0]);
    // The second target is unknown: its slot is all zeros.
    let hidden = layout.field("targets[1].relative_position").unwrap();
    assert!(obs[hidden.offset..hidden.offset + 8]
        .iter()
        .all(|&v| v == 0.0));
    // The box's face y = 15 is 5 m from the centre, 4.75 m from the body ball's surface.
    close(get(&layout, &obs, "obstacles[0].distance"), &[4.75 / 15.0]);
    close(
        get(&layout, &obs, "obstacles[0].vector"),
        &[0.0, 4.75 / 15.0, 0.0],
    );
    close(get(&layout, &obs, "obstacles[0].mask"), &[1.0]);
    close(get(&layout, &obs, "obstacles[1].mask"), &[0.0]);
    close(
        get(&layout, &obs, "uavs[0].relative_position"),
        &[3.0 / diagonal, 4.0 / diagonal, 0.0],
    );
    close(get(&layout, &obs, "uavs[0].mask"), &[1.0]);
    close(get(&layout, &obs, "uavs[1].mask"), &[0.0]);
}

#[test]
fn observations_stay_within_their_bounds() {
    let mut world = World::new(Scenario::from_toml(SCENARIO).unwrap()).unwrap();
    world.reset(3);
    let layout = agent_layout(world.scenario());
    let (low, high) = (layout.low(), layout.high());
    let mut out = vec![0.0; layout.size()];
    let mut scratch = ObservationScratch::default();
    let mut i = 0u32;
    while !world.is_done() && i < 300 {
        i += 1;
        let a = (f64::from(i) * 0.37).sin();
        world
            .step(&[[a, 1.0, -0.2, a], [-1.0, a, 0.1, 0.0]])
            .unwrap();
        for uav in 0..2 {
            write_agent_observation(&world, uav, &mut scratch, &mut out).unwrap();
            for (k, v) in out.iter().enumerate() {
                assert!(low[k] <= *v && *v <= high[k], "value {k} = {v}");
            }
        }
    }
}

#[test]
fn state_has_every_object() {
    let mut world = World::new(Scenario::from_toml(SCENARIO).unwrap()).unwrap();
    world.reset(0);
    let layout = state_layout(world.scenario());
    assert_eq!(layout.size(), 2 * 9 + 2 * 5 + 4);
    let mut out = vec![f32::NAN; layout.size()];
    write_state(&world, &mut out).unwrap();
    assert!(out.iter().all(|v| v.is_finite()));
    let f = layout.field("target_1.known").unwrap();
    assert_eq!(out[f.offset], 0.0);
}

/// `observation.relative_scale = 20` m: relative positions of targets and teammates are in units
/// of 20 m (not the 53.85 m diagonal), beyond ±1 clipped; bad scales name the field.
#[test]
fn relative_scale_divides_relative_positions_by_a_fixed_length() {
    let text = format!("[observation]\nrelative_scale = 20.0\n{SCENARIO}");
    let mut world = World::new(Scenario::from_toml(&text).unwrap()).unwrap();
    world.reset(0);
    let (layout, obs) = observe(&world, 0);
    close(
        get(&layout, &obs, "targets[0].relative_position"),
        &[10.0 / 20.0, 0.0, -7.5 / 20.0],
    );
    close(
        get(&layout, &obs, "uavs[0].relative_position"),
        &[3.0 / 20.0, 4.0 / 20.0, 0.0],
    );
    let text = format!("[observation]\nrelative_scale = 5.0\n{SCENARIO}");
    let mut world = World::new(Scenario::from_toml(&text).unwrap()).unwrap();
    world.reset(0);
    let (layout, obs) = observe(&world, 0);
    close(
        get(&layout, &obs, "targets[0].relative_position"),
        &[1.0, 0.0, -1.0],
    );
    for bad in ["-1.0", "nan", "1e-9", "1e9"] {
        let text = format!("[observation]\nrelative_scale = {bad}\n{SCENARIO}");
        let err = Scenario::from_toml(&text).and_then(World::new).unwrap_err();
        assert!(
            err.to_string().contains("observation.relative_scale"),
            "{bad}: {err}"
        );
    }
}

/// `observation.target_line_of_sight` inserts one value per target slot before its mask, 1 where
/// no obstacle stands between the UAV and the target, and leaves every other value as it was.
#[test]
fn line_of_sight_slots_say_which_targets_the_box_hides() {
    // A third known target behind the box (x 8–12, y 15–17, z 0–10) as UAV 0 at (10, 10, 8) sees
    // it; UAV 1 at (13, 14, 8) passes the box's corner at x > 12.
    let text = format!("{SCENARIO}\n[[targets]]\nposition = [10.0, 25.0, 0.5]\n");
    let plain = Scenario::from_toml(&text).unwrap();
    let mut with_sight = plain.clone();
    with_sight.observation.target_line_of_sight = true;
    let kinds = observation_entity_kinds(&with_sight);
    assert_eq!(kinds[0].width, OBSERVATION_ENTITIES[0].width + 1);
    for (uav, expected) in [(0, [1.0, 0.0, 0.0]), (1, [1.0, 0.0, 1.0])] {
        let mut a = World::new(plain.clone()).unwrap();
        let mut b = World::new(with_sight.clone()).unwrap();
        a.reset(0);
        b.reset(0);
        let (layout_a, obs_a) = observe(&a, uav);
        let (layout_b, obs_b) = observe(&b, uav);
        assert_eq!(layout_b.size(), layout_a.size() + 3);
        let sight: Vec<f32> = (0..3)
            .map(|k| get(&layout_b, &obs_b, &format!("targets[{k}].line_of_sight"))[0])
            .collect();
        assert_eq!(sight, expected, "UAV {uav}");
        for f in layout_a.fields() {
            assert_eq!(
                get(&layout_a, &obs_a, &f.name),
                get(&layout_b, &obs_b, &f.name),
                "UAV {uav}: {}",
                f.name
            );
        }
        // Each slot still ends in its mask (the unknown target 1's slot is empty).
        let slot = kinds[0].width;
        let first = layout_b
            .field("targets[0].relative_position")
            .unwrap()
            .offset;
        let masks: Vec<f32> = (0..3).map(|k| obs_b[first + slot * (k + 1) - 1]).collect();
        assert_eq!(masks, [1.0, 0.0, 1.0]);
    }
}
