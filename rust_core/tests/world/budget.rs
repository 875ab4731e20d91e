//! The `[budget]` distance budget: when a UAV leaves play, against the closed form of its flight.
use super::*;

/// One kinematic UAV under a velocity command of 1 m/s along x, from rest, with `budget` m.
fn budget_world(budget: f64) -> World {
    let text = hover_scenario(&format!("max_steps = 0\n[budget]\ndistance = {budget}"))
        + &uav_block([5.0, 20.0, 10.0], "command = \"velocity\"");
    world_from(&text)
}

/// The kinematic model under a velocity command accelerates at max_accel = 3 m/s² to 1 m/s
/// (reached at t = 1/3 s, 1/6 m flown), then cruises: 10 m are flown at t = 10 − 1/6 + 1/3 =
/// 10.1667 s, inside decision step 102 (t in (10.1, 10.2] s), 33 sub-steps from its edges. The UAV
/// leaves play in that step, having flown 10 m plus less than one sub-step (0.002 m); with no
/// budget the same UAV flies on.
#[test]
fn a_uav_leaves_play_in_the_step_its_distance_reaches_the_budget() {
    let action = [[0.5, 0.0, 0.0, 0.0]]; // 0.5 · max_speed 2 m/s
    let mut world = budget_world(10.0);
    let mut free = budget_world(0.0);
    let mut left_at = None;
    for step in 1..=110u64 {
        let outcome = world.step(&action).unwrap();
        free.step(&action).unwrap();
        assert!(!outcome.collided[0]);
        if outcome.budget_spent[0] {
            assert!(left_at.is_none(), "budget spent twice");
            left_at = Some(step);
            let mut rewards = [f64::NAN];
            step_rewards(&world.scenario().reward, &outcome, &mut rewards);
            assert_eq!(rewards, [0.0], "no collision penalty, nothing measured");
            assert!(
                outcome.terminated,
                "the only UAV left play: the episode ends"
            );
            break;
        }
    }
    assert_eq!(left_at, Some(102));
    let (flown, _, _) = world.uav_totals(0).unwrap();
    assert!((10.0..10.0 + 0.002 + 1e-9).contains(&flown), "{flown}");
    assert_eq!(world.alive(), vec![false]);
    assert_eq!(world.collision(0).unwrap(), None);
    assert!(world.budget_spent(0).unwrap());
    for _ in 102..110 {
        free.step(&action).unwrap();
    }
    assert_eq!(free.alive(), vec![true]);
    assert!(free.uav_totals(0).unwrap().0 > 10.5);
}

/// Snapshots carry a spent budget (a disabled UAV without a collision is refused unless its
/// budget is spent): the restored world is the same world.
#[test]
fn snapshots_carry_a_spent_budget() {
    let mut world = budget_world(0.5);
    let mut outcome = world.step(&[[0.5, 0.0, 0.0, 0.0]]).unwrap();
    while !outcome.budget_spent[0] {
        outcome = world.step(&[[0.5, 0.0, 0.0, 0.0]]).unwrap();
    }
    let bytes = world.snapshot().unwrap();
    let restored = World::from_snapshot(&bytes).unwrap();
    assert!(restored.budget_spent(0).unwrap());
    assert_eq!(
        restored.uav_totals(0).unwrap(),
        world.uav_totals(0).unwrap()
    );
    assert_eq!(restored.snapshot().unwrap(), bytes);
}

#[test]
fn budget_values_out_of_range_and_unknown_keys_name_the_field() {
    for bad in ["-1.0", "nan", "1e8", "inf"] {
        let text = hover_scenario(&format!("[budget]\ndistance = {bad}"))
            + &uav_block([5.0, 20.0, 10.0], "");
        let err = Scenario::from_toml(&text).and_then(World::new).unwrap_err();
        assert!(err.to_string().contains("budget.distance"), "{bad}: {err}");
    }
    let text = hover_scenario("[budget]\nenergy = 1.0") + &uav_block([5.0, 20.0, 10.0], "");
    let err = Scenario::from_toml(&text).unwrap_err();
    assert!(err.to_string().contains("energy"), "{err}");
}
