//! A world over from its reset (every sensor uninformative: nothing can be learned) in a batch:
//! its next step ends the episode (reward 0, the world's own flags, the world not moved), the
//! auto-reset follows the mode, and snapshots of every such state restore.
use rust_core::batch::*;
use rust_core::scenario::Scenario;

/// One UAV whose sensor reads every class alike: the world terminates at its reset.
fn uninformative() -> Scenario {
    Scenario::from_toml(
        "num_classes = 3\nmax_steps = 50\n\
         workspace = { min = [0.0, 0.0, 0.0], max = [40.0, 40.0, 15.0] }\n\
         [[uavs]]\nposition = [5.0, 5.0, 2.0]\n\
         sensor = { kind = \"table\", matrix = [[0.2, 0.3, 0.5], [0.2, 0.3, 0.5], [0.2, 0.3, 0.5]] }\n\
         [[targets]]\nposition = [20.0, 20.0, 1.0]\n",
    )
    .expect("valid")
}

/// One step's rewards, terminated, episode_over and reset.
type Flags = (Vec<f64>, Vec<bool>, Vec<bool>, Vec<bool>);

/// Steps a 2-world batch 4 times and returns each step's flags, checking that every state in
/// between snapshots and restores.
fn play(mode: AutoresetMode) -> Vec<Flags> {
    let scenario = uninformative();
    let mut batch = BatchWorld::new(scenario, 2, 7, mode, 1).expect("the test's inputs are valid");
    assert!(
        batch
            .world(0)
            .expect("the test's inputs are valid")
            .is_done(),
        "the world is over at its reset"
    );
    let mut out = BatchOutputs::for_batch(&batch);
    // Stale values a step must overwrite.
    out.rewards.fill(1.0);
    out.truncated.fill(true);
    let start = batch
        .world(0)
        .expect("the test's inputs are valid")
        .configuration(0)
        .expect("the test's inputs are valid");
    // An action that is not finite is ignored: no agent of an ended world acts.
    let actions = vec![[f64::NAN, 0.0, 1.0, 0.0]; 2];
    let mut steps = Vec::new();
    for _ in 0..4 {
        let snapshot = batch.snapshot().expect("the test's inputs are valid");
        BatchWorld::from_snapshot(&snapshot, 1).expect("the state before the step restores");
        batch
            .step(&actions, out.buffers())
            .expect("the test's inputs are valid");
        let world = batch.world(0).expect("the test's inputs are valid");
        assert_eq!(world.steps(), 0, "the world never moves");
        assert_eq!(
            world.configuration(0).expect("the test's inputs are valid"),
            start
        );
        assert_eq!(out.truncated, [false, false]);
        steps.push((
            out.rewards.clone(),
            out.terminated.clone(),
            out.episode_over.clone(),
            out.reset.clone(),
        ));
    }
    steps
}

#[test]
fn next_step_mode_ends_then_resets_on_alternate_steps() {
    let (ended, restarted) = (
        (vec![0.0; 2], vec![true; 2], vec![true; 2], vec![false; 2]),
        (vec![0.0; 2], vec![false; 2], vec![false; 2], vec![true; 2]),
    );
    let expected = vec![ended.clone(), restarted.clone(), ended, restarted];
    assert_eq!(play(AutoresetMode::NextStep), expected);
}

#[test]
fn same_step_mode_ends_and_resets_in_every_step() {
    let ended_and_reset = (vec![0.0; 2], vec![true; 2], vec![true; 2], vec![true; 2]);
    assert_eq!(play(AutoresetMode::SameStep), vec![ended_and_reset; 4]);
}
