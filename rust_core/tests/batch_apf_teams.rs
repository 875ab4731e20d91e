//! The APF batched as a `TeamPolicy` against its independent reference: one `ApfTeam` per single world, each
//! world reset `(episode_seed(seed, k), i)` and its team seeded `apf_seed(world seed, i)`,
//! stepped with its own planned actions across auto-resets and a reset with the same seed.
use rust_core::batch::*;
use rust_core::policies::{ApfTeam, TeamPolicy};
use rust_core::scenario::{generate, GeneratorSpec, Scenario};
use rust_core::world::World;
use rust_core::Error;

#[path = "support/batch_step.rs"]
mod batch_step;
use batch_step::step_batch;

/// Three UAVs among obstacles, episodes of 15 steps so that the batch auto-resets twice.
fn scenario() -> Scenario {
    let mut s = generate(&GeneratorSpec {
        num_uavs: 3,
        num_targets: 5,
        num_static_obstacles: 6,
        num_moving_obstacles: 1,
        workspace_size: [40.0, 40.0, 20.0],
        seed: 11,
        ..GeneratorSpec::default()
    })
    .expect("generated");
    s.max_steps = 15;
    s
}

/// World `index` of the batch replayed alone, by the documented seeding rules.
struct SingleFollower {
    world: World,
    team: ApfTeam,
    index: usize,
    episode: u64,
}

impl SingleFollower {
    fn new(scenario: &Scenario, seed: u64, index: usize) -> Self {
        let world = World::new(scenario.clone()).expect("valid");
        let team = ApfTeam::new(world.num_uavs(), 0);
        let mut follower = SingleFollower {
            world,
            team,
            index,
            episode: 0,
        };
        follower.start(seed);
        follower
    }

    fn start(&mut self, seed: u64) {
        let world_seed = episode_seed(seed, self.episode);
        self.world.reset_indexed(world_seed, self.index as u64);
        self.team.reset(apf_seed(world_seed, self.index));
    }

    /// Plans, steps with the plan (same-step auto-reset), returns the plan.
    fn step(&mut self, seed: u64) -> Vec<[f64; 4]> {
        let mut plan = vec![[0.0; 4]; self.world.num_uavs()];
        self.team.act(&self.world, &mut plan).expect("plans");
        let outcome = self.world.step(&plan).expect("steps");
        if outcome.terminated || outcome.truncated {
            self.episode += 1;
            self.start(seed);
        }
        plan
    }
}

#[test]
fn batched_apf_plans_as_one_team_per_single_world() {
    let (n, seed, steps) = (4, 21, 40);
    let scenario = scenario();
    let mut batch =
        BatchWorld::new(scenario.clone(), n, seed, AutoresetMode::SameStep, 2).expect("batch");
    let r = batch.num_agents();
    let mut apf = BatchTeams::new(&batch, || Ok(ApfTeam::new(r, 0))).expect("teams");
    let mut singles: Vec<_> = (0..n)
        .map(|i| SingleFollower::new(&scenario, seed, i))
        .collect();
    let mut actions = vec![[0.0; 4]; n * r];
    let mut moved = false;
    for step in 0..steps {
        apf.act(&batch, &mut actions).expect("batch plans");
        for (i, single) in singles.iter_mut().enumerate() {
            let plan = single.step(seed);
            assert_eq!(
                &actions[i * r..(i + 1) * r],
                &plan[..],
                "world {i}, step {step}"
            );
        }
        moved |= actions.iter().flatten().any(|&v| v != 0.0);
        step_batch(&mut batch, &actions);
    }
    assert!(moved, "the planners should command some motion");
    assert!(
        batch.episode(0).expect("world 0") >= 2,
        "auto-resets were exercised"
    );
}

#[test]
fn reset_with_the_same_seed_restarts_the_planners() {
    let (n, seed) = (2, 5);
    let mut batch =
        BatchWorld::new(scenario(), n, seed, AutoresetMode::NextStep, 1).expect("batch");
    let r = batch.num_agents();
    let size = batch.observation_size();
    let mut apf = BatchTeams::new(&batch, || Ok(ApfTeam::new(r, 0))).expect("teams");
    let mut first = vec![[0.0; 4]; n * r];
    apf.act(&batch, &mut first).expect("plans");
    let mut actions = first.clone();
    for _ in 0..6 {
        step_batch(&mut batch, &actions);
        apf.act(&batch, &mut actions).expect("plans");
    }
    batch
        .reset(seed, &mut vec![0.0; n * r * size])
        .expect("resets");
    let mut again = vec![[0.0; 4]; n * r];
    apf.act(&batch, &mut again).expect("plans");
    assert_eq!(first, again);
}

#[test]
fn mismatched_batch_or_buffer_is_an_error() {
    let batch = BatchWorld::new(scenario(), 2, 0, AutoresetMode::NextStep, 1).expect("batch");
    let other = BatchWorld::new(scenario(), 3, 0, AutoresetMode::NextStep, 1).expect("batch");
    let r = batch.num_agents();
    let mut apf = BatchTeams::new(&batch, || Ok(ApfTeam::new(r, 0))).expect("teams");
    assert!(apf.act(&other, &mut vec![[0.0; 4]; 3 * r]).is_err());
    assert!(apf.act(&batch, &mut vec![[0.0; 4]; r]).is_err());
}

/// Every world's team as bytes, to compare teams.
fn team_bytes(teams: &BatchTeams<ApfTeam>) -> Vec<Vec<u8>> {
    (0..teams.num_envs())
        .map(|i| teams.team(i).expect("team").snapshot().expect("bytes"))
        .collect()
}

/// Steps `batch` three times with `teams` and `reference` acting alike, then asks `teams` for
/// an interruptible decision whose hook always says stop. `None` when the decision ended before
/// the hook was first asked (one poll interval), otherwise the teams' bytes before the call.
fn interrupt_after_three_steps(
    batch: &mut BatchWorld,
    teams: &mut BatchTeams<ApfTeam>,
    reference: &mut BatchTeams<ApfTeam>,
) -> Option<Vec<Vec<u8>>> {
    let mut actions = vec![[0.0; 4]; batch.num_envs() * batch.num_agents()];
    for _ in 0..3 {
        reference.act(batch, &mut actions).expect("plans");
        teams.act(batch, &mut actions).expect("plans");
        step_batch(batch, &actions);
    }
    let before = team_bytes(teams);
    let mut asked = 0;
    let result = teams.act_interruptible(batch, &mut actions, &mut || {
        asked += 1;
        true
    });
    if asked == 0 {
        assert!(result.is_ok());
        return None;
    }
    assert_eq!(result, Err(Error::Interrupted));
    Some(before)
}

#[test]
fn an_interrupted_batch_decision_puts_every_team_back() {
    // The hook is asked only after a poll interval (50 ms) of planning: the batch doubles until
    // planning it on one thread lasts that long.
    let seed = 3;
    let mut n = 1024;
    loop {
        let mut batch =
            BatchWorld::new(scenario(), n, seed, AutoresetMode::NextStep, 1).expect("batch");
        let r = batch.num_agents();
        let make = || Ok(ApfTeam::new(r, 0));
        let mut teams = BatchTeams::new(&batch, make).expect("teams");
        let mut reference = BatchTeams::new(&batch, make).expect("teams");
        let Some(before) = interrupt_after_three_steps(&mut batch, &mut teams, &mut reference)
        else {
            assert!(n < 1 << 15, "{n} worlds planned within one poll interval");
            n *= 2;
            continue;
        };
        assert_eq!(team_bytes(&teams), before, "every team is put back");
        let (mut expected, mut got) = (vec![[0.0; 4]; n * r], vec![[0.0; 4]; n * r]);
        for step in 0..3 {
            reference.act(&batch, &mut expected).expect("plans");
            teams.act(&batch, &mut got).expect("plans");
            assert_eq!(got, expected, "step {step} after the interruption");
            step_batch(&mut batch, &got);
        }
        return;
    }
}
