//! The look-ahead batched as a `TeamPolicy` against its reference, one `LookaheadTeam` per single
//! world seeded by the documented rules, and its snapshots.
use rust_core::batch::*;
use rust_core::policies::{ApfTeam, LookaheadParams, LookaheadTeam, TeamPolicy};
use rust_core::scenario::{generate, GeneratorSpec, Scenario};
use rust_core::world::World;

#[path = "support/batch_step.rs"]
mod batch_step;
use batch_step::step_batch;

/// Three UAVs among obstacles, episodes of 40 steps.
fn scenario() -> Scenario {
    let mut s = generate(&GeneratorSpec {
        num_uavs: 3,
        num_targets: 6,
        num_static_obstacles: 6,
        num_moving_obstacles: 1,
        workspace_size: [40.0, 40.0, 20.0],
        seed: 11,
        ..GeneratorSpec::default()
    })
    .expect("generated");
    s.max_steps = 40;
    s
}

fn make(r: usize) -> impl Fn() -> rust_core::Result<LookaheadTeam> {
    make_as(r, false)
}

/// [`make`], the privileged ceiling when `privileged`.
fn make_as(r: usize, privileged: bool) -> impl Fn() -> rust_core::Result<LookaheadTeam> {
    move || {
        let params = LookaheadParams {
            rollouts: 2,
            distance_budget: 40.0,
            privileged,
            ..LookaheadParams::default()
        };
        LookaheadTeam::new(r, 0, params)
    }
}

#[test]
fn batched_lookahead_plans_as_one_team_per_single_world() {
    let (n, seed, steps) = (3, 21, 50);
    let scenario = scenario();
    let mut batch =
        BatchWorld::new(scenario.clone(), n, seed, AutoresetMode::SameStep, 2).expect("batch");
    let r = batch.num_agents();
    let mut teams = BatchTeams::new(&batch, make(r)).expect("teams");
    // World i replayed alone: reset (episode_seed(seed, k), i), its team apf_seed(world seed, i).
    let mut singles: Vec<(World, LookaheadTeam, u64)> = (0..n)
        .map(|i| {
            let mut world = World::new(scenario.clone()).unwrap();
            world.reset_indexed(seed, i as u64);
            let mut team = make(r)().unwrap();
            team.reset(apf_seed(seed, i));
            (world, team, 0)
        })
        .collect();
    let mut actions = vec![[0.0; 4]; n * r];
    let mut rollouts = 0;
    for step in 0..steps {
        teams.act(&batch, &mut actions).expect("batch plans");
        for (i, (world, team, episode)) in singles.iter_mut().enumerate() {
            let mut plan = vec![[0.0; 4]; r];
            team.act(world, &mut plan).unwrap();
            assert_eq!(
                &actions[i * r..(i + 1) * r],
                &plan[..],
                "world {i}, step {step}"
            );
            rollouts += team.stats().rollouts;
            let outcome = world.step(&plan).unwrap();
            if outcome.terminated || outcome.truncated {
                *episode += 1;
                let world_seed = episode_seed(seed, *episode);
                world.reset_indexed(world_seed, i as u64);
                team.reset(apf_seed(world_seed, i));
            }
        }
        step_batch(&mut batch, &actions);
    }
    assert!(rollouts > 0, "the planners simulated");
    assert!(
        batch.episode(0).expect("world 0") >= 1,
        "auto-resets were exercised"
    );
}

/// Two worlds and their look-ahead teams (privileged when `privileged`) after 12 planned steps,
/// with the last actions.
fn played_teams(privileged: bool) -> (BatchWorld, BatchTeams<LookaheadTeam>, Vec<[f64; 4]>) {
    let mut batch = BatchWorld::new(scenario(), 2, 8, AutoresetMode::NextStep, 1).expect("batch");
    let r = batch.num_agents();
    let mut teams = BatchTeams::new(&batch, make_as(r, privileged)).expect("teams");
    let mut actions = vec![[0.0; 4]; batch.num_envs() * r];
    for _ in 0..12 {
        teams.act(&batch, &mut actions).expect("plans");
        step_batch(&mut batch, &actions);
    }
    (batch, teams, actions)
}

/// `teams` and `restored` plan the same actions for 20 more steps of `batch`.
fn plans_alike(
    batch: &mut BatchWorld,
    teams: &mut BatchTeams<LookaheadTeam>,
    restored: &mut BatchTeams<LookaheadTeam>,
    actions: &mut Vec<[f64; 4]>,
) {
    let mut again = vec![[0.0; 4]; actions.len()];
    for step in 0..20 {
        teams.act(batch, actions).expect("plans");
        restored.act(batch, &mut again).expect("plans");
        assert_eq!(again, *actions, "step {step} after the restore");
        step_batch(batch, actions);
    }
}

#[test]
fn a_snapshot_of_the_teams_plans_on_as_the_teams() {
    let (mut batch, mut teams, mut actions) = played_teams(false);
    let bytes = teams.snapshot().expect("snapshot");
    let mut restored = BatchTeams::<LookaheadTeam>::from_snapshot(&bytes).expect("restores");
    assert_eq!(
        restored.snapshot().expect("snapshot"),
        bytes,
        "the same state"
    );
    assert!(
        restored.team(0).unwrap().stats().rollouts > 0,
        "mid-episode, after rollouts"
    );
    plans_alike(&mut batch, &mut teams, &mut restored, &mut actions);
    // Another kind's bytes, a cut or a flipped byte are refused.
    assert!(BatchTeams::<ApfTeam>::from_snapshot(&bytes).is_err());
    assert!(BatchTeams::<LookaheadTeam>::from_snapshot(&bytes[..bytes.len() - 1]).is_err());
    let mut flipped = bytes.clone();
    *flipped.last_mut().unwrap() ^= 1;
    assert!(BatchTeams::<LookaheadTeam>::from_snapshot(&flipped).is_err());
}

#[test]
fn a_snapshot_of_privileged_teams_restores_them_privileged() {
    let (mut batch, mut teams, mut actions) = played_teams(true);
    let n = batch.num_envs();
    let bytes = teams.snapshot().expect("snapshot");
    let mut restored = BatchTeams::<LookaheadTeam>::from_snapshot(&bytes).expect("restores");
    for i in 0..n {
        assert!(restored.team(i).unwrap().params().privileged, "team {i}");
    }
    assert_eq!(restored.snapshot().expect("snapshot"), bytes);
    plans_alike(&mut batch, &mut teams, &mut restored, &mut actions);
    // The flags are the snapshot's tail: cut off, the teams would come back fair, and a cut
    // of one byte is refused.
    assert!(BatchTeams::<LookaheadTeam>::from_snapshot(&bytes[..bytes.len() - 1]).is_err());
}
