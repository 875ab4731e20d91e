//! The batch against independent references: N single worlds seeded `(seed, i)` stepped with
//! the same actions, and the same batch on 1 and 2 threads.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rust_core::batch::*;
use rust_core::flight::DynamicsMode;
use rust_core::observation::{agent_layout, write_agent_observation, ObservationScratch};
use rust_core::scenario::{generate, GeneratorSpec, Scenario};
use rust_core::world::{step_rewards, World};

/// Three UAVs, short episodes (truncation at 8 steps), uav_0 starting 0.4 m above the ground so
/// that a downward push crashes it: episodes end both ways and dead agents occur.
fn scenario(dynamics: DynamicsMode) -> Scenario {
    let mut s = generate(&GeneratorSpec {
        num_uavs: 3,
        num_targets: 4,
        num_static_obstacles: 4,
        num_moving_obstacles: 1,
        workspace_size: [40.0, 40.0, 20.0],
        seed: 3,
        ..GeneratorSpec::default()
    })
    .expect("generated");
    s.max_steps = 8;
    s.uavs[0].position[2] = 0.4;
    for uav in &mut s.uavs {
        uav.dynamics = dynamics;
    }
    s
}

/// Step `step` of the scripted actions: uniform in [-1, 1], uav_0 of even worlds pushing down.
fn actions(n: usize, r: usize, step: u64) -> Vec<[f64; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(1000 + step);
    (0..n * r)
        .map(|k| {
            let mut a = [(); 4].map(|_| rng.random_range(-1.0..1.0));
            if k % r == 0 && (k / r) % 2 == 0 {
                a[2] = -1.0;
            }
            a
        })
        .collect()
}

/// What one single world reports for one agent-step, by the same rules the batch documents,
/// recomputed from the World API alone.
struct Reference {
    world: World,
    scratch: ObservationScratch,
    index: u64,
    episode: u64,
    pending_reset: bool,
}

fn observe(world: &World, scratch: &mut ObservationScratch, size: usize) -> Vec<f32> {
    let mut out = vec![0.0; world.num_uavs() * size];
    for (j, row) in out.chunks_exact_mut(size).enumerate() {
        write_agent_observation(world, j, scratch, row).expect("observes");
    }
    out
}

#[derive(Debug, PartialEq)]
struct Report {
    observations: Vec<f32>,
    final_observations: Option<Vec<f32>>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    active: Vec<bool>,
    truncated: bool,
    episode_over: bool,
    reset: bool,
}

impl Reference {
    fn new(scenario: &Scenario, seed: u64, index: u64) -> Self {
        let mut world = World::new(scenario.clone()).expect("valid");
        world.reset_indexed(seed, index);
        Reference {
            world,
            scratch: ObservationScratch::default(),
            index,
            episode: 0,
            pending_reset: false,
        }
    }

    fn new_episode(&mut self, seed: u64) {
        self.episode += 1;
        self.world
            .reset_indexed(episode_seed(seed, self.episode), self.index);
    }

    fn step(&mut self, seed: u64, mode: AutoresetMode, actions: &[[f64; 4]]) -> Report {
        let size = agent_layout(self.world.scenario()).size();
        let r = self.world.num_uavs();
        if self.pending_reset {
            self.pending_reset = false;
            self.new_episode(seed);
            return Report {
                observations: observe(&self.world, &mut self.scratch, size),
                final_observations: None,
                rewards: vec![0.0; r],
                terminated: vec![false; r],
                active: vec![false; r],
                truncated: false,
                episode_over: false,
                reset: true,
            };
        }
        let alive_before = self.world.alive();
        let outcome = self.world.step(actions).expect("valid actions");
        let mut rewards = vec![0.0; r];
        step_rewards(&self.world.scenario().reward, &outcome, &mut rewards);
        for (reward, alive) in rewards.iter_mut().zip(&alive_before) {
            if !alive {
                *reward = 0.0;
            }
        }
        let terminated = self
            .world
            .alive()
            .iter()
            .map(|alive| !alive || outcome.terminated)
            .collect();
        let over = outcome.terminated || outcome.truncated;
        let last = observe(&self.world, &mut self.scratch, size);
        let (observations, final_observations, reset) = match (over, mode) {
            (true, AutoresetMode::SameStep) => {
                self.new_episode(seed);
                (
                    observe(&self.world, &mut self.scratch, size),
                    Some(last),
                    true,
                )
            }
            (true, AutoresetMode::NextStep) => {
                self.pending_reset = true;
                (last, None, false)
            }
            (false, _) => (last, None, false),
        };
        Report {
            observations,
            final_observations,
            rewards,
            terminated,
            active: alive_before,
            truncated: outcome.truncated,
            episode_over: over,
            reset,
        }
    }
}

fn batch_report(
    out: &BatchOutputs,
    i: usize,
    r: usize,
    size: usize,
    mode: AutoresetMode,
) -> Report {
    let rows = i * r * size..(i + 1) * r * size;
    let agents = i * r..(i + 1) * r;
    let has_final = mode == AutoresetMode::SameStep && out.reset[i];
    Report {
        observations: out.observations[rows.clone()].to_vec(),
        final_observations: has_final.then(|| out.final_observations[rows].to_vec()),
        rewards: out.rewards[agents.clone()].to_vec(),
        terminated: out.terminated[agents.clone()].to_vec(),
        active: out.active[agents].to_vec(),
        truncated: out.truncated[i],
        episode_over: out.episode_over[i],
        reset: out.reset[i],
    }
}

fn assert_batch_matches_single_worlds(dynamics: DynamicsMode, mode: AutoresetMode, n: usize) {
    let scenario = scenario(dynamics);
    let (seed, steps) = (77, 20);
    let mut batch = BatchWorld::new(scenario.clone(), n, 0, mode, 2).expect("batch");
    let (r, size) = (batch.num_agents(), batch.observation_size());
    let mut out = BatchOutputs::for_batch(&batch);
    batch.reset(seed, &mut out.observations).expect("reset");
    let mut references: Vec<Reference> = (0..n)
        .map(|i| Reference::new(&scenario, seed, i as u64))
        .collect();
    for (i, reference) in references.iter_mut().enumerate() {
        let first = observe(&reference.world, &mut reference.scratch, size);
        assert_eq!(first, out.observations[i * r * size..(i + 1) * r * size]);
    }
    let (mut resets, mut dead_agent_steps) = (0, 0);
    for step in 0..steps {
        let actions = actions(n, r, step);
        batch.step(&actions, out.buffers()).expect("step");
        for (i, reference) in references.iter_mut().enumerate() {
            let expected = reference.step(seed, mode, &actions[i * r..(i + 1) * r]);
            let actual = batch_report(&out, i, r, size, mode);
            assert_eq!(actual, expected, "world {i}, step {step}");
            resets += usize::from(actual.reset);
            dead_agent_steps += actual
                .terminated
                .iter()
                .zip(&actual.active)
                .filter(|(t, a)| **t && !**a)
                .count();
        }
    }
    // The script must exercise auto-reset and masked (already collided) agents.
    assert!(resets >= n, "only {resets} resets");
    assert!(dead_agent_steps > 0, "no collided agent was masked");
}

#[test]
fn next_step_batch_equals_single_worlds_full_dynamics() {
    assert_batch_matches_single_worlds(DynamicsMode::Full, AutoresetMode::NextStep, 5);
}

#[test]
fn same_step_batch_equals_single_worlds_full_dynamics() {
    assert_batch_matches_single_worlds(DynamicsMode::Full, AutoresetMode::SameStep, 5);
}

#[test]
fn next_step_batch_equals_single_worlds_kinematic() {
    assert_batch_matches_single_worlds(DynamicsMode::Kinematic, AutoresetMode::NextStep, 5);
}

#[test]
fn same_step_batch_equals_single_worlds_kinematic() {
    assert_batch_matches_single_worlds(DynamicsMode::Kinematic, AutoresetMode::SameStep, 5);
}

/// A batch of one world steps it on the calling thread, not the pool: still the same world.
#[test]
fn a_batch_of_one_equals_the_single_world() {
    for dynamics in [DynamicsMode::Full, DynamicsMode::Kinematic] {
        for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
            assert_batch_matches_single_worlds(dynamics, mode, 1);
        }
    }
}

/// Everything a run of `steps` steps writes, concatenated.
fn run(n: usize, threads: usize, steps: u64) -> (Vec<f32>, Vec<f64>, Vec<bool>) {
    let scenario = scenario(DynamicsMode::Full);
    let mut batch =
        BatchWorld::new(scenario, n, 5, AutoresetMode::SameStep, threads).expect("batch");
    assert_eq!(batch.threads(), threads);
    let r = batch.num_agents();
    let mut out = BatchOutputs::for_batch(&batch);
    let (mut observations, mut rewards, mut flags) = (Vec::new(), Vec::new(), Vec::new());
    for step in 0..steps {
        batch
            .step(&actions(n, r, step), out.buffers())
            .expect("step");
        observations.extend(&out.observations);
        observations.extend(&out.final_observations);
        rewards.extend(&out.rewards);
        flags.extend(&out.terminated);
        flags.extend(&out.reset);
    }
    (observations, rewards, flags)
}

#[test]
fn one_and_two_threads_give_identical_results() {
    assert_eq!(run(6, 1, 15), run(6, 2, 15));
}

#[test]
fn a_world_does_not_depend_on_the_batch_size() {
    let scenario = scenario(DynamicsMode::Kinematic);
    let mode = AutoresetMode::NextStep;
    let mut small = BatchWorld::new(scenario.clone(), 2, 9, mode, 1).expect("batch");
    let mut large = BatchWorld::new(scenario, 7, 9, mode, 2).expect("batch");
    let (r, size) = (small.num_agents(), small.observation_size());
    let mut small_out = BatchOutputs::for_batch(&small);
    let mut large_out = BatchOutputs::for_batch(&large);
    for step in 0..12 {
        // World 1 gets the same actions in both batches; the others differ.
        let large_actions = actions(7, r, step);
        let mut small_actions = actions(2, r, step + 500);
        small_actions[r..2 * r].copy_from_slice(&large_actions[r..2 * r]);
        small
            .step(&small_actions, small_out.buffers())
            .expect("step");
        large
            .step(&large_actions, large_out.buffers())
            .expect("step");
        assert_eq!(
            batch_report(&small_out, 1, r, size, mode),
            batch_report(&large_out, 1, r, size, mode),
            "step {step}"
        );
    }
}

#[test]
fn a_nan_action_is_rejected_naming_world_and_agent_and_nothing_moves() {
    let mut batch = BatchWorld::new(
        scenario(DynamicsMode::Kinematic),
        4,
        0,
        AutoresetMode::NextStep,
        1,
    )
    .expect("batch");
    let r = batch.num_agents();
    let mut out = BatchOutputs::for_batch(&batch);
    let mut bad = actions(4, r, 0);
    bad[3 * r + 1][2] = f64::NAN;
    let err = batch.step(&bad, out.buffers()).expect_err("nan rejected");
    assert_eq!(err.to_string(), "world 3, uav_1: action[2] is nan");
    assert_eq!(batch.world(0).expect("world").steps(), 0);
    let short = actions(3, r, 0);
    assert!(batch.step(&short, out.buffers()).is_err());
}

#[test]
fn bad_arguments_are_errors() {
    let s = scenario(DynamicsMode::Kinematic);
    assert!(BatchWorld::new(s.clone(), 0, 0, AutoresetMode::NextStep, 1).is_err());
    assert!("sometimes".parse::<AutoresetMode>().is_err());
    let mut batch = BatchWorld::new(s, 2, 0, AutoresetMode::SameStep, 1).expect("batch");
    let mut too_short = vec![0.0; 3];
    assert!(batch.reset(1, &mut too_short).is_err());
    assert!(batch.world(2).is_err());
}

#[test]
fn the_focus_agent_crashing_ends_its_world_episode() {
    let mut batch = BatchWorld::new(
        scenario(DynamicsMode::Kinematic),
        4,
        0,
        AutoresetMode::NextStep,
        1,
    )
    .expect("batch");
    assert!(batch.set_episode_ends_with(Some(3)).is_err());
    batch
        .set_episode_ends_with(Some(0))
        .expect("agent 0 exists");
    let r = batch.num_agents();
    let mut out = BatchOutputs::for_batch(&batch);
    let mut crashes = 0;
    for step in 0..16 {
        batch
            .step(&actions(4, r, step), out.buffers())
            .expect("step");
        for i in 0..4 {
            let crashed = out.active[i * r] && out.terminated[i * r];
            crashes += usize::from(crashed);
            if crashed {
                assert!(out.episode_over[i], "world {i} went on after uav_0 crashed");
            }
        }
    }
    assert!(crashes > 0, "the script must crash uav_0 somewhere");
}

/// A batch of `n` worlds of [`scenario`] at `substeps` physics sub-steps per decision step, reset.
fn batch_with_substeps(
    dynamics: DynamicsMode,
    n: usize,
    substeps: usize,
) -> (BatchWorld, BatchOutputs) {
    let mut s = scenario(dynamics);
    s.physics_dt = s.decision_period / substeps as f64;
    let mut batch = BatchWorld::new(s, n, 11, AutoresetMode::NextStep, 2).expect("batch");
    let mut out = BatchOutputs::for_batch(&batch);
    batch.reset(11, &mut out.observations).expect("reset");
    (batch, out)
}

#[test]
fn an_interrupted_long_step_puts_every_world_back() {
    // 3 UAVs × 40 worlds × 5,000 sub-steps: above the polling threshold.
    let (n, substeps) = (40, 5_000);
    assert!(3 * n * substeps > STEP_WORK_BEFORE_POLLING);
    let (mut batch, mut out) = batch_with_substeps(DynamicsMode::Full, n, substeps);
    let (mut reference, mut reference_out) = batch_with_substeps(DynamicsMode::Full, n, substeps);
    let before = batch.snapshot().expect("snapshot");
    let moves = actions(n, 3, 0);
    let mut asked = 0;
    let result = batch.step_interruptible(&moves, out.buffers(), &mut || {
        asked += 1;
        true
    });
    assert_eq!(result, Err(rust_core::Error::Interrupted));
    assert!(asked >= 1);
    assert_eq!(batch.snapshot().expect("snapshot"), before, "a world moved");
    // Stepped again, the batch is the one that was never interrupted.
    batch.step(&moves, out.buffers()).expect("steps");
    reference
        .step(&moves, reference_out.buffers())
        .expect("steps");
    assert_eq!(out.observations, reference_out.observations);
    assert_eq!(out.rewards, reference_out.rewards);
}
