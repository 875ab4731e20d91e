//! Interrupted steps: the hook is polled during a long step, and an interrupted step leaves the
//! world exactly as it was (compared through its snapshot bytes).
use super::*;
use rust_core::Error;

/// 20,000 sub-steps per decision (physics 0.002 s, decision 40 s): polled every 16,384 UAV
/// sub-steps with one UAV.
fn long_step_world() -> World {
    let text = hover_scenario("").replace("decision_period = 0.1", "decision_period = 40.0");
    let mut world = world_from(&(text + &uav_block([20.0, 20.0, 10.0], "")));
    world.reset(4);
    // Velocity commands: a small action moves the UAV (a hover would be a fixed point) without
    // taking it out of the workspace in 40 s.
    world
        .set_command_kind(0, rust_core::flight::CommandKind::Velocity)
        .expect("the test's inputs are valid");
    world
}

const MOVE: [[f64; 4]; 1] = [[0.01, 0.01, 0.0, 0.0]];

#[test]
fn an_interrupted_step_changes_nothing_and_a_declined_poll_steps_as_usual() {
    let mut world = long_step_world();
    assert_eq!(world.substeps_per_step(), 20_000);
    world.step(&MOVE).unwrap();
    assert!(world.alive()[0] && !world.is_done());
    let before = world.snapshot().unwrap();
    let mut polls = 0;
    let mut outcome = StepOutcome::default();
    let err = world
        .step_into_interruptible(&MOVE, &mut outcome, &mut || {
            polls += 1;
            true
        })
        .unwrap_err();
    assert_eq!(err, Error::Interrupted);
    assert_eq!(polls, 1);
    assert_eq!(world.snapshot().unwrap(), before);
    // A hook that never stops gives the plain step's result.
    let mut reference = World::from_snapshot(&before).unwrap();
    let expected = reference.step(&MOVE).unwrap();
    let mut polled = 0;
    world
        .step_into_interruptible(&MOVE, &mut outcome, &mut || {
            polled += 1;
            false
        })
        .unwrap();
    assert_eq!(outcome, expected);
    assert_eq!(polled, 1);
    assert_ne!(world.snapshot().unwrap(), before, "the step moved nothing");
    assert_eq!(world.snapshot().unwrap(), reference.snapshot().unwrap());
}
