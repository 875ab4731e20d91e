"""baselines/imitate.py: behaviour cloning's samples are the single-world expert's observations
and actions, a tiny DAgger run writes a checkpoint the leaderboard plays on every suite entry,
and a run resumes after its last round."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from baseline_scripts import load_baseline  # noqa: E402

import uav_info_env as uie  # noqa: E402

TINY = [
    "--steps-per-round", "12", "--epochs", "1", "--batch-size", "64", "--eval-seeds", "0",
    "--validation-fraction", "0", "--entity-hidden", "8", "--max-steps", "60",
]  # fmt: skip


def test_behaviour_cloning_records_the_single_world_experts_actions(tmp_path: Path) -> None:
    """World 0 of the batch, seeded s, is the single env reset with seed s, flown by the
    single-world informative greedy reset with s: its UAVs' rows must be that episode's
    observations and the expert's actions, step by step."""
    imitate = load_baseline("imitate")
    out = tmp_path / "bc"
    imitate.main(["--scenario", "paper_heterogeneous", "--num-worlds", "2", "--rounds", "1", "--seed", "0",
                  "--out", str(out), *TINY])  # fmt: skip
    data = np.load(out / "dataset.npz")
    x, y = data["train_x"], data["train_y"]
    env = uie.parallel_env("paper_heterogeneous", max_steps=60)
    expert = uie.InformativeGreedyPolicy(env)
    observations, _ = env.reset(seed=0)  # round 0 seeds the worlds with seed * 1_000_003 + 0
    expert.reset(seed=0)
    r = len(env.possible_agents)
    assert x.shape[0] == 12 * 2 * r  # nobody crashes in 12 steps: every row is live
    for step in range(12):
        actions = expert(observations)
        rows = slice(step * 2 * r, step * 2 * r + r)  # world 0's UAVs come first in each step
        np.testing.assert_array_equal(x[rows], np.stack([observations[a] for a in env.possible_agents]))
        np.testing.assert_allclose(y[rows], np.stack([actions[a] for a in env.possible_agents]), rtol=0, atol=1e-6)
        observations, *_ = env.step(actions)


# A cluttered map on which the look-ahead leaves the informative greedy's goal at its first
# decision (seed 0), so its labels cannot pass for the greedy's.
CLUTTER = dict(
    num_uavs=4, num_targets=10, num_static_obstacles=0, target_clutter=2, clutter_distance=[4.0, 12.0],
    obstacle_half_width=[1.0, 2.5], workspace_size=[80.0, 80.0, 25.0], obstacle_height=[25.0, 25.0],
    start_spread=10.0, seed=1,
)  # fmt: skip


@pytest.mark.parametrize(
    "expert, params", [("lookahead", {}), ("lookahead[horizon=0,candidates=3]", {"horizon": 0, "candidates": 3})]
)
def test_the_lookahead_expert_labels_with_the_single_world_lookahead(tmp_path: Path, expert: str, params: dict) -> None:
    """``--expert lookahead`` (or ``lookahead[...]``): world 0 of the batch, seeded s, flown by its
    labels, is the single env reset with s flown by the single-world look-ahead of the same
    parameters reset with s (the distance budget the scenario's, here the training budget), and
    those labels are neither the informative greedy's nor, with parameters, the default
    look-ahead's."""
    from uav_info_env.train.checkpoint_env import EnvOptions

    imitate = load_baseline("imitate")
    scenario = EnvOptions(budget_distance=100.0).apply(uie.generate_scenario(**CLUTTER))
    path = tmp_path / "clutter.toml"
    path.write_text(scenario.to_toml())
    out = tmp_path / "bc"
    imitate.main(["--scenario", str(path), "--expert", expert, "--budget-distance", "100", "--num-worlds", "2",
                  "--rounds", "1", "--seed", "0", "--out", str(out), *TINY])  # fmt: skip
    y = np.load(out / "dataset.npz")["train_y"]
    labels = {}
    for name, make_expert in (
        ("chosen", lambda env: uie.LookaheadPolicy(env, params=params)),
        ("default", uie.LookaheadPolicy),
        ("greedy", uie.InformativeGreedyPolicy),
    ):
        env = uie.parallel_env(scenario, max_steps=60)
        observations, _ = env.reset(seed=0)
        policy = make_expert(env)
        policy.reset(seed=0)
        steps = []
        for _ in range(12):
            actions = policy(observations)
            steps.append(np.stack([actions[a] for a in env.possible_agents]))
            observations, *_ = env.step(actions)
        labels[name] = np.stack(steps)
    r = labels["chosen"].shape[1]
    assert y.shape[0] == 12 * 2 * r  # nobody crashes in 12 steps: every row is live
    world_0 = np.stack([y[step * 2 * r : step * 2 * r + r] for step in range(12)])
    np.testing.assert_allclose(world_0, labels["chosen"], rtol=0, atol=1e-6)
    assert not np.allclose(labels["chosen"], labels["greedy"], atol=1e-3)
    if params:
        assert not np.allclose(labels["chosen"], labels["default"], atol=1e-3)


def tiny_config(tmp_path: Path) -> Path:
    config = tmp_path / "tiny.toml"
    config.write_text(
        'scenario = "paper_single"\n'
        '[[parts]]\nscenario = "paper_single"\nnum_worlds = 2\n'
        "[[parts]]\ngenerate = { num_uavs = 3, num_targets = 7, seed = 9 }\nnum_worlds = 2\n"
    )
    return config


@pytest.mark.slow
def test_a_tiny_dagger_run_writes_a_checkpoint_the_leaderboard_plays_everywhere(tmp_path: Path) -> None:
    imitate = load_baseline("imitate")
    out = tmp_path / "run"
    imitate.main(["--config", str(tiny_config(tmp_path)), "--rounds", "2", "--beta", "0", "--out", str(out), *TINY])
    rows = list(csv.DictReader(open(out / "imitate.csv")))
    assert [int(r["round"]) for r in rows] == [0, 1]
    assert int(rows[1]["samples"]) == int(rows[0]["samples"]) + int(rows[1]["round_samples"])
    assert (out / "model.zip").exists()

    from uav_info_env.benchmark import load_suite
    from uav_info_env.benchmark.cli import main as benchmark_main

    board = tmp_path / "board"
    assert benchmark_main(["--policy", str(out / "model.zip"), "--seeds-per-entry", "1", "--max-steps", "20",
                           "--out", str(board), "--no-progress"]) == 0  # fmt: skip
    report = json.loads((board / "leaderboard.json").read_text())
    assert report["rows"]["ppo:model"]["incompatible"] == {}
    played = [e["entry"] for e in report["episodes"]["ppo:model"]]
    assert played == [e["name"] for e in load_suite()["entries"]]


@pytest.mark.slow
def test_a_run_resumes_after_its_last_round(tmp_path: Path) -> None:
    imitate = load_baseline("imitate")
    common = ["--config", str(tiny_config(tmp_path)), "--out", str(tmp_path / "run"), *TINY]
    imitate.main([*common, "--rounds", "1"])
    first = np.load(tmp_path / "run" / "dataset.npz")["train_x"]
    imitate.main([*common, "--rounds", "2", "--resume"])
    rows = list(csv.DictReader(open(tmp_path / "run" / "imitate.csv")))
    assert [int(r["round"]) for r in rows] == [0, 1]
    after = np.load(tmp_path / "run" / "dataset.npz")["train_x"]
    np.testing.assert_array_equal(after[: len(first)], first)  # round 0's samples kept, round 1's added
    assert len(after) == int(rows[1]["samples"]) > len(first)
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert [r["round"] for r in run["rounds"]] == [0, 1]


def test_a_bad_option_is_refused() -> None:
    imitate = load_baseline("imitate")
    with pytest.raises(SystemExit):
        imitate.parse_args(["--beta", "1.5"])


@pytest.mark.slow
def test_ppo_starts_from_the_imitation_policy(tmp_path: Path) -> None:
    """ppo.py --init-from loads the imitation network's weights: with a vanishing learning rate
    the trained model still acts as the imitation model."""
    imitate, ppo = load_baseline("imitate"), load_baseline("ppo")
    config = tiny_config(tmp_path)
    imitate.main(["--config", str(config), "--rounds", "1", "--out", str(tmp_path / "bc"), *TINY])
    ppo.main(["--config", str(config), "--policy", "entity", "--entity-hidden", "8", "--init-from",
              str(tmp_path / "bc" / "model.zip"), "--learning-rate", "1e-12", "--total-timesteps", "64",
              "--n-steps", "8", "--batch-size", "64", "--n-epochs", "1", "--eval-every", "100000",
              "--eval-seeds", "1", "--eval-max-steps", "5", "--max-steps", "60", "--out", str(tmp_path / "ft"),
              "--no-progress"])  # fmt: skip
    from stable_baselines3 import PPO

    teacher = PPO.load(tmp_path / "bc" / "model.zip", device="cpu")
    student = PPO.load(tmp_path / "ft" / "model.zip", device="cpu")
    obs = np.load(tmp_path / "bc" / "dataset.npz")["train_x"][:50]
    np.testing.assert_allclose(
        student.predict(obs, deterministic=True)[0], teacher.predict(obs, deterministic=True)[0], atol=1e-6
    )
    assert float(student.policy.log_std.mean()) == pytest.approx(-1.0)


@pytest.mark.slow
def test_a_run_that_fails_in_its_first_round_leaves_nothing(tmp_path: Path, monkeypatch) -> None:
    """A round is written only once it has finished: a failure inside round 0 leaves no
    imitate.csv, no round and no data set for a later --resume."""
    imitate = load_baseline("imitate")

    def fail(*_: object) -> None:
        raise RuntimeError("evaluation failed")

    monkeypatch.setattr(imitate, "evaluate", fail)
    out = tmp_path / "run"
    with pytest.raises(RuntimeError, match="evaluation failed"):
        imitate.main(["--config", str(tiny_config(tmp_path)), "--rounds", "1", "--out", str(out), *TINY])
    assert not out.exists() or sorted(p.name for p in out.rglob("*")) == []


@pytest.mark.slow
def test_a_resume_after_a_round_cut_short_redoes_that_round(tmp_path: Path, monkeypatch) -> None:
    """A session stopped while writing round 1 (its network saved, its data set not): the next
    --resume continues after round 0, the last finished round, and the outputs list each round
    once, with round 1's samples added to round 0's."""
    imitate = load_baseline("imitate")
    common = ["--config", str(tiny_config(tmp_path)), "--out", str(tmp_path / "run"), *TINY]
    imitate.main([*common, "--rounds", "1"])
    round_0 = np.load(tmp_path / "run" / "dataset.npz")["train_x"]
    savez = np.savez

    def stop(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez", stop)
    with pytest.raises(KeyboardInterrupt):
        imitate.main([*common, "--rounds", "2", "--resume"])
    monkeypatch.setattr(np, "savez", savez)
    imitate.main([*common, "--rounds", "2", "--resume"])
    rows = list(csv.DictReader(open(tmp_path / "run" / "imitate.csv")))
    assert [int(r["round"]) for r in rows] == [0, 1]
    after = np.load(tmp_path / "run" / "dataset.npz")["train_x"]
    np.testing.assert_array_equal(after[: len(round_0)], round_0)
    assert len(after) == int(rows[1]["samples"]) == len(round_0) + int(rows[1]["round_samples"])
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert [r["round"] for r in run["rounds"]] == [0, 1]


@pytest.mark.slow
def test_a_run_whose_data_set_does_not_name_its_round_resumes_after_its_newest_round(tmp_path: Path) -> None:
    """Data sets written before they named their round: the newest round's network is theirs."""
    imitate = load_baseline("imitate")
    common = ["--config", str(tiny_config(tmp_path)), "--out", str(tmp_path / "run"), *TINY]
    imitate.main([*common, "--rounds", "1"])
    dataset = tmp_path / "run" / "dataset.npz"
    with np.load(dataset) as saved:
        arrays = {k: saved[k] for k in saved.files if k != "round"}
    np.savez(dataset, **arrays)
    imitate.main([*common, "--rounds", "2", "--resume"])
    rows = list(csv.DictReader(open(tmp_path / "run" / "imitate.csv")))
    assert [int(r["round"]) for r in rows] == [0, 1]
    assert len(np.load(dataset)["train_x"]) == int(rows[1]["samples"]) > len(arrays["train_x"])
