"""The look-ahead search planner from Python: with no rollouts it is the informative greedy
action for action; batched it acts as one team per single world; it repeats itself per seed;
its snapshots restore; bad parameters raise a ParameterError naming the field; and the
benchmark plays it by name against each entry's budget."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from batched_reference import play_against_singles
from small_grid_world import actions_of, small_world

import uav_info_env as uie
from uav_info_env import World
from uav_info_env.benchmark.specs import open_policy
from uav_info_env.envs.vector import BatchEnv
from uav_info_env.policies import BatchLookaheadPolicy

FAST = {"rollouts": 1, "distance_budget": 40.0}


def test_no_rollouts_is_the_informative_greedy_action_for_action() -> None:
    ours = actions_of(lambda w: uie.LookaheadPolicy(w, params={"rollouts": 0}), seed=2)
    theirs = actions_of(uie.InformativeGreedyPolicy, seed=2)
    assert len(ours) > 50
    np.testing.assert_array_equal(ours, theirs)


def test_the_planner_repeats_itself_per_seed_and_simulates() -> None:
    made = []

    def make(world):
        made.append(uie.LookaheadPolicy(world, params=FAST))
        return made[-1]

    first, again = actions_of(make, seed=3, steps=60), actions_of(make, seed=3, steps=60)
    np.testing.assert_array_equal(first, again)
    assert made[0].stats == made[1].stats and made[0].stats["rollouts"] > 0


def test_batched_lookahead_equals_one_team_per_single_world() -> None:
    env = BatchEnv(small_world(max_steps=20), 2, seed=7, autoreset_mode="same_step", threads=2)
    policy = BatchLookaheadPolicy(env, params=FAST)
    episode, _ = play_against_singles(env, policy, lambda w: uie.LookaheadPolicy(w, params=FAST), 7, 30)
    assert min(episode) >= 1 and policy.stats(0)["rollouts"] >= 0


@pytest.mark.parametrize("privileged", [False, True])
def test_snapshots_and_pickles_of_the_batched_teams_plan_on_alike(privileged: bool) -> None:
    env = BatchEnv(small_world(), 2, seed=1, autoreset_mode="next_step", threads=1)
    policy = BatchLookaheadPolicy(env, params=dict(FAST, privileged=privileged))
    env.reset(seed=1)
    for _ in range(8):
        env.step(policy.actions().astype(np.float32))
    teams = policy._teams
    restored = uie._core.BatchTeams.from_snapshot(teams.snapshot())
    pickled = pickle.loads(pickle.dumps(teams))
    for _ in range(8):
        expected = teams.act(env.batch)
        np.testing.assert_array_equal(restored.act(env.batch), expected)
        np.testing.assert_array_equal(pickled.act(env.batch), expected)
        env.step(expected.astype(np.float32))
    with pytest.raises(uie.SnapshotError):
        uie._core.BatchTeams.from_snapshot(teams.snapshot()[:-3])


def test_bad_parameters_raise_a_parameter_error_naming_the_field() -> None:
    world = World(small_world())
    for params, field in [
        ({"candidates": 0}, "candidates"),
        ({"rollouts": 5000}, "rollouts"),
        ({"distance_budget": -1.0}, "distance_budget"),
        ({"horizon": 10**7}, "horizon"),
        ({"base": {"cell_size": 0.0}}, "base.cell_size"),
        ({"speed": 3.0}, "unknown field"),
        ({"privileged": "yes"}, "privileged"),
        ({"horizon": 2**63}, "horizon: must be at most"),  # beyond TOML's integers, in u64
        ({"base": {"restarts": 2**64 - 1}}, "base.restarts: must be at most"),
    ]:
        with pytest.raises(uie.ParameterError, match=field):
            uie.LookaheadPolicy(world, params=params)
    with pytest.raises(uie.ParameterError, match="rollouts"):
        uie.LookaheadPolicy(world, params={"rollouts": -1})


def test_the_benchmark_opens_it_by_name_with_parameters() -> None:
    assert open_policy("lookahead").name == "lookahead"
    policy = open_policy("lookahead[rollouts=3,candidates=2]")
    assert policy.name == "lookahead[rollouts=3,candidates=2]"
    env = uie.parallel_env(scenario=small_world())
    actor = policy.actor([env], 50.0)
    team = actor.instances[0]._team
    assert team is not None
    for bad in ["lookahead[rollouts]", "lookahead[rollouts=x]", "lookahead(rollouts=1)", "lookahead[privileged=yes]"]:
        with pytest.raises(uie.UavInfoError):
            open_policy(bad)


def test_any_u64_seed_is_taken() -> None:
    # Seeds take the whole u64 range, beyond what TOML's integers (i64) hold.
    for seed in [2**63, 2**64 - 1]:
        played = actions_of(lambda w: uie.LookaheadPolicy(w, params={"seed": seed, **FAST}), seed=3, steps=30)  # noqa: B023
        assert played.shape == (30, 3, 4) and np.isfinite(played).all()


def test_the_privileged_setting_reaches_the_engine_and_is_labelled_on_the_board() -> None:
    # Its rollouts run on the real world: other branches, other choices somewhere in the episode
    # (rollouts 0 is the informative greedy with or without it).
    deep = {"rollouts": 2, "candidates": 3, "horizon": 0, "distance_budget": 40.0}
    fair = actions_of(lambda w: uie.LookaheadPolicy(w, params=deep), seed=1, steps=60)
    privileged = actions_of(lambda w: uie.LookaheadPolicy(w, params=dict(deep, privileged=True)), seed=1, steps=60)
    assert not np.array_equal(fair, privileged)
    greedy = actions_of(uie.InformativeGreedyPolicy, seed=2)
    np.testing.assert_array_equal(
        actions_of(lambda w: uie.LookaheadPolicy(w, params={"rollouts": 0, "privileged": True}), seed=2), greedy
    )
    from uav_info_env.benchmark.policy import NOT_FAIR
    from uav_info_env.benchmark.report import label

    for text in ["lookahead_privileged", "lookahead[privileged=true,rollouts=2]"]:
        env = uie.parallel_env(scenario=small_world())
        board = open_policy(text)
        assert board.actor([env], 50.0).instances[0]._team is not None
    assert open_policy("lookahead_privileged").name == "lookahead_privileged"
    assert "not a fair competitor" in label("lookahead_privileged") == NOT_FAIR["lookahead_privileged"]
