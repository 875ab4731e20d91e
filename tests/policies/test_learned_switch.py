"""The learned switch rule and its training data from Python: with no predicted gain it is the
informative greedy action for action, batched it acts as one team per single world, a constant
gain above the margin switches every choice; the look-ahead's recorded choices carry the
features their doc gives (numpy references from the world's own state) and the gains its switch
rule read; bad parameter files and bad calls raise a ParameterError naming what is at fault; and
the benchmark plays it from its file."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from batched_reference import play_against_singles
from small_grid_world import actions_of, small_world

import uav_info_env as uie
from uav_info_env import World
from uav_info_env.benchmark.specs import open_policy
from uav_info_env.envs.vector import UavBatchEnv
from uav_info_env.policies import BatchLearnedSwitchPolicy, read_switch_params

RADIUS = 20.0  # rust_core::policies::goal_features::NEIGHBOURHOOD_RADIUS


def constant_gain(gain: float) -> dict:
    return {"network": {"output_bias": gain}}


def test_no_predicted_gain_is_the_informative_greedy_action_for_action() -> None:
    theirs = actions_of(uie.InformativeGreedyPolicy, seed=2)
    assert len(theirs) > 50
    for params in [None, {"candidates": 4}, constant_gain(0.5) | {"margin": 0.5}]:
        ours = actions_of(lambda w: uie.LearnedSwitchPolicy(w, params=params), seed=2)  # noqa: B023
        np.testing.assert_array_equal(ours, theirs)


def test_a_gain_above_the_margin_switches_every_choice() -> None:
    made = []

    def make(world):
        made.append(uie.LearnedSwitchPolicy(world, params=constant_gain(1.0)))
        return made[-1]

    ours = actions_of(make, seed=2)
    stats = made[0].stats
    assert stats["choices"] > 0 and stats["switches"] == stats["choices"], stats
    assert not np.array_equal(ours, actions_of(uie.InformativeGreedyPolicy, seed=2))


def test_batched_rule_equals_one_team_per_single_world() -> None:
    params = constant_gain(1.0)
    env = UavBatchEnv(small_world(max_steps=20), 2, seed=7, autoreset_mode="same_step", threads=2)
    policy = BatchLearnedSwitchPolicy(env, params=params)
    episode, _ = play_against_singles(env, policy, lambda w: uie.LearnedSwitchPolicy(w, params=params), 7, 30)
    assert min(episode) >= 1 and policy.stats(0)["switches"] > 0


def test_recorded_choices_carry_the_documented_features_and_the_planners_gains() -> None:
    budget = 40.0
    world = World(small_world())
    world.reset(4)
    n = world.num_uavs
    team = uie._core.GridBaselineTeam("lookahead", n, 4, {"rollouts": 3, "candidates": 3, "distance_budget": budget})
    team.reset(4)
    team.record_choices(True)
    flown, checked = 0.0, 0
    for _ in range(200):
        if world.terminated or world.truncated:
            break
        actions = team.act(world)
        c = team.take_choices()
        targets, uavs = world.target_positions(), world.configurations()[:, :3]
        values, known, alive = world.information_values(), world.target_known(), world.alive()
        for k in range(len(c["gain"])):
            u = int(c["uav"][k])
            for goal, f in [(c["greedy_goal"][k], c["features"][k, :8]), (c["candidate"][k], c["features"][k, 8:])]:
                at = targets[goal]
                others = [np.linalg.norm(uavs[o] - at) / 100 for o in range(n) if o != u and alive[o]]
                near = [
                    values[u, t]
                    for t in range(len(targets))
                    if t != goal and known[t] and np.linalg.norm(targets[t] - at) <= RADIUS
                ]
                np.testing.assert_allclose(f[0], values[u, goal], rtol=1e-12)
                assert f[3] in (0.0, 1.0)
                np.testing.assert_allclose(f[4], np.linalg.norm(at - uavs[u]) / 100, rtol=1e-9)
                np.testing.assert_allclose(f[5], min([5.0, *others]), rtol=1e-9)
                np.testing.assert_allclose(f[6], sum(max(v, 0.0) for v in near), rtol=1e-9, atol=1e-12)
                np.testing.assert_allclose(f[7], max(0.0, 1 - flown / (budget * n)), rtol=1e-9)
                # The log of the greedy's score from the value and the path length (offset 1 m).
                np.testing.assert_allclose(f[2], math.log(f[0] / (100 * f[1] + 1.0)), rtol=1e-9)
                checked += 1
        flown += float(np.sum(world.step(actions)["distance_flown"]))
    assert checked > 10, "no recorded choice was checked"
    assert team.take_choices()["features"].shape == (0, 16)


def test_bad_parameter_files_and_calls_raise_a_parameter_error(tmp_path) -> None:
    world = World(small_world())
    for text, match in [
        ("{", "is not JSON"),
        ("[1, 2]", "JSON object"),
        (json.dumps({"margin": "x"}), "margin"),
        (json.dumps({"network": {"hidden_bias": [1.0]}}), "network.hidden_bias"),
        (json.dumps({"network": {"input_scale": [1.0] * 3}}), "network.input_scale"),
        (json.dumps({"rollouts": 3}), "unknown field"),
    ]:
        path = tmp_path / "params.json"
        path.write_text(text)
        with pytest.raises(uie.ParameterError, match=match):
            read_switch_params(path)
    with pytest.raises(uie.ParameterError, match="cannot read"):
        read_switch_params(tmp_path / "missing.json")
    with pytest.raises(uie.ParameterError, match="candidates"):
        uie.LearnedSwitchPolicy(world, params={"candidates": 0})
    greedy = uie._core.GridBaselineTeam("informative_greedy", 3)
    with pytest.raises(uie.ParameterError, match="kind"):
        greedy.record_choices(True)
    with pytest.raises(uie.ParameterError, match="kind"):
        greedy.take_choices()


def test_the_benchmark_plays_it_from_its_file(tmp_path) -> None:
    path = tmp_path / "switch.json"
    path.write_text(json.dumps(constant_gain(1.0)))
    policy = open_policy(f"learned_switch[params={path}]")
    assert policy.name == "learned_switch" and "sha256" in policy.source
    changed = open_policy(f"learned_switch[params={path},margin=2]", name="held")
    assert changed.name == "held" and changed.source.endswith("with margin=2.0")

    def switches(board) -> int:
        env = uie.parallel_env(scenario=small_world())
        observations, _ = env.reset(seed=2)
        instance = board.actor([env], 50.0).instances[0]
        instance.reset(seed=2)
        for _ in range(60):
            if not env.agents:
                break
            observations, *_ = env.step(instance(observations))
        return instance.stats["switches"]

    # The constant gain of 1 bit switches; under a margin of 2 bits, never.
    assert switches(policy) > 0 and switches(changed) == 0
    for bad in [
        "learned_switch",
        "learned_switch[params=]",
        f"learned_switch[file={path}]",
        "learned_switch[margin=1]",
        f"learned_switch[params={path},margin=x]",
        f"learned_switch[params={path},margin=nan]",
        f"learned_switch[params={path},candidates=0]",
        f"learned_switch[params={path},candidates=1.5]",
    ]:
        with pytest.raises(uie.UavInfoError, match="learned_switch"):
            open_policy(bad)


def test_the_committed_rule_replays_its_committed_episodes() -> None:
    from pathlib import Path

    from uav_info_env.benchmark.play import play_entry
    from uav_info_env.suite import load_suite

    root = Path(__file__).resolve().parents[2]
    board = json.loads((root / "results/training_runs/learned_switch/board/leaderboard.json").read_text())
    entry = next(e for e in load_suite("v2")["entries"] if e["name"] == "procedural_8uav")
    params = root / "results/checkpoints/learned_switch.json"
    for row, spec in [
        ("learned_switch", f"learned_switch[params={params}]"),
        ("learned_switch_margin0", f"learned_switch[params={params},margin=0]"),
    ]:
        committed = {e["seed"]: e for e in board["episodes"][row] if e["entry"] == "procedural_8uav"}
        played = play_entry(open_policy(spec, name=row), entry, [0, 1, 2])
        for episode in played:
            expected = committed[episode["seed"]]
            assert episode["budget_removed_pct"] == pytest.approx(expected["budget_removed_pct"], abs=1e-9), (
                row,
                episode["seed"],
            )
            assert episode["distance_m"] == pytest.approx(expected["distance_m"], abs=1e-9)
