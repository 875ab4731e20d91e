//! The `apf_plus` extensions and Sec. V-A's rule on small worlds: each threshold is checked on
//! both sides of its value (a mutation that zeroes it or halves it flips an assertion), and the
//! zeroing rule against the definition (same sensor model: worthless; other model: untouched).
use super::apf_team::{measurement_coming, most_attractive_target_point};
use super::{ApfTeam, TeamPolicy};
use crate::planner::{PlannerMode, PlannerParams, ValueZeroing};
use crate::scenario::Scenario;
use crate::world::World;

/// UAV 0 (wide, σ = 5) right above target 0, UAV 1 (wide) and UAV 2 (precise) far from it;
/// target 1 right below UAV 2. Target 0's class is 15 (within the precise sensor's [5, 25]). `planner` is the scenario's `[planner]` table.
fn world(planner: &str) -> World {
    let text = format!(
        r#"
dwell_time = 0.3
[workspace]
min = [0.0, 0.0, 0.0]
max = [80.0, 80.0, 20.0]
[planner]
{planner}
[[uavs]]
position = [10.0, 10.0, 8.0]
sensor = {{ kind = "gaussian", sigma = 5.0 }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[uavs]]
position = [70.0, 10.0, 8.0]
sensor = {{ kind = "gaussian", sigma = 5.0 }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[uavs]]
position = [40.0, 70.0, 8.0]
sensor = {{ kind = "range_limited", lo = 5, hi = 25, sigma = 0.1, outside = "confined" }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[targets]]
position = [10.0, 10.0, 0.5]
true_class = 15
[[targets]]
position = [40.0, 70.0, 0.5]
"#
    );
    let mut world = World::new(Scenario::from_toml(&text).expect("valid")).expect("world");
    world.reset(3);
    world
}

/// Hovers every UAV (zero actions) until UAV 0 has measured target 0.
fn until_uav0_measures(world: &mut World) {
    let hover = vec![[0.0; 4]; world.num_uavs()];
    for _ in 0..50 {
        if world.measured_by(0, 0).unwrap() {
            return;
        }
        world.step(&hover).expect("step");
    }
    panic!("UAV 0 never measured target 0");
}

#[test]
fn paper_rule_zeroes_the_value_for_every_uav_with_the_measuring_sensor_only() {
    let mut world = world("");
    until_uav0_measures(&mut world);
    let paper = PlannerParams::paper();
    let plus = PlannerParams::plus();
    // UAV 1 carries UAV 0's sensor: worthless under Sec. V-A, its own expected bits per UAV.
    let own = world.information_value(1, 0).unwrap();
    assert!(own > 0.3, "a second σ = 5 reading is worth {own} bits");
    assert_eq!(world.planner_value(1, 0, &paper).unwrap(), 0.0);
    assert_eq!(world.planner_value(1, 0, &plus).unwrap(), own);
    assert_eq!(world.attracting_value(1, 0, &paper).unwrap(), 0.0);
    // UAV 2's sensor has not measured it: untouched by either rule.
    let precise = world.information_value(2, 0).unwrap();
    assert!(precise > 0.0);
    assert_eq!(world.planner_value(2, 0, &paper).unwrap(), precise);
    // The measuring UAV itself: zero under both.
    assert_eq!(world.planner_value(0, 0, &paper).unwrap(), 0.0);
    assert_eq!(world.planner_value(0, 0, &plus).unwrap(), 0.0);
    // An unmeasured target keeps its value under the paper's rule.
    assert!(world.planner_value(1, 1, &paper).unwrap() > 3.0);
    let per_uav = PlannerParams {
        value_zeroing: ValueZeroing::PerUav,
        ..paper
    };
    assert_eq!(world.planner_value(1, 0, &per_uav).unwrap(), own);
}

/// The precise UAV 2 above target 1 (uniform prior: 0.36 bits to it, 3.67 to the wide UAVs):
/// with `attraction_min_value` above its value the target is left to the wide teammates, below
/// it the precise UAV holds to measure. The threshold is set at 1.5 × and 0.9 × the value, so
/// replacing it by 0 or halving it where the team reads it flips the first case.
#[test]
fn attraction_threshold_leaves_a_low_value_to_a_teammate_on_both_sides_of_it() {
    let probe = world("");
    let own = probe.information_value(2, 1).unwrap();
    let teammate = probe.information_value(0, 1).unwrap();
    assert!(own > 0.2 && own < 0.5 && teammate > 3.0, "{own} {teammate}");
    for (factor, held) in [(1.5, false), (0.9, true)] {
        let mut world = world(&format!("attraction_min_value = {}", factor * own));
        // One hovering step starts UAV 2's dwell timer on target 1.
        world.step(&[[0.0; 4]; 3]).unwrap();
        assert!(world.dwell_count(2, 1).unwrap() > 0);
        assert!(!world.measured_by(2, 1).unwrap());
        let params = world.scenario().planner.clone();
        assert_eq!(
            measurement_coming(&world, 2, &params).unwrap(),
            held,
            "× {factor}"
        );
        let expected = if held { own } else { 0.0 };
        assert_eq!(world.attracting_value(2, 1, &params).unwrap(), expected);
        // Through the team: measuring mode only when the target is held.
        let mut team = ApfTeam::new(3, 0);
        let mut actions = vec![[0.0; 4]; 3];
        team.act(&world, &mut actions).unwrap();
        let mode = team.modes()[2];
        assert_eq!(mode == PlannerMode::Measuring, held, "× {factor}: {mode:?}");
    }
}

/// `escape_min_value` at 1.5 × and 0.9 × the precise UAV 2's 0.36 bits (uniform priors: the
/// same on both targets): no escape goal above it, a goal below it.
#[test]
fn escape_threshold_keeps_low_values_out_of_escapes_on_both_sides_of_it() {
    let probe = world("");
    let own = probe.information_value(2, 1).unwrap();
    assert_eq!(probe.information_value(2, 0).unwrap(), own);
    for (factor, goal) in [(1.5, false), (0.9, true)] {
        let world = world(&format!("escape_min_value = {}", factor * own));
        let point = most_attractive_target_point(&world, 2).unwrap();
        assert_eq!(point.is_some(), goal, "× {factor}: {point:?}");
    }
}
