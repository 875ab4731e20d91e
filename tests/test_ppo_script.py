"""baselines/ppo.py on a tiny budget: it writes a checkpoint the leaderboard's PPOPolicy loads,
an evaluation CSV whose APF level is what the APF planner removes on the same seeds (replayed
here through the ParallelEnv), the learning-curve PNG and the budget."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

import uav_info_env as uie
from baseline_scripts import load_baseline

pytest.importorskip("stable_baselines3")


def apf_entropy_removed(seed: int, max_steps: int) -> float:
    env = uie.parallel_env("paper_heterogeneous", max_steps=max_steps)
    policy = uie.APFPolicy(env)
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    start = env.world.total_entropy
    while env.agents:
        observations, *_ = env.step(policy(observations))
    return start - env.world.total_entropy


def test_tiny_training_run_writes_what_the_leaderboard_needs(tmp_path: Path) -> None:
    script = load_baseline("ppo")
    script.main(
        [
            "--scenario", "paper_heterogeneous", "--total-timesteps", "512", "--num-worlds", "2",
            "--n-steps", "64", "--batch-size", "64", "--n-epochs", "1", "--max-steps", "60",
            "--eval-every", "256", "--eval-seeds", "2", "--out", str(tmp_path), "--no-progress",
            "--target-slots", "12",
        ]
    )  # fmt: skip
    with open(tmp_path / "eval.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["agent_steps"]) for r in rows] == [256, 512]
    apf_level = (apf_entropy_removed(1000, 60) + apf_entropy_removed(1001, 60)) / 2
    assert float(rows[0]["apf_entropy_removed_bits"]) == pytest.approx(apf_level, abs=1e-9)
    assert all(float(r["ppo_entropy_removed_bits"]) >= 0 for r in rows)

    run = json.loads((tmp_path / "run.json").read_text())
    assert run["agent_steps"] == 512 and run["train_wall_s"] > 0
    assert run["scenario"] == "paper_heterogeneous" and run["target_slots"] == 12
    assert (tmp_path / "learning_curve.png").stat().st_size > 0
    assert (tmp_path / "checkpoints" / "ppo_256.zip").exists()

    from uav_info_env.sb3 import PPOPolicy

    # 12 target slots: the checkpoint also plays paper_single (10 targets, 1 UAV) with 12 slots.
    for name in ("paper_heterogeneous", "paper_single"):
        env = uie.parallel_env(name, max_steps=3, observation__target_slots=12)
        observations, _ = env.reset(seed=0)
        assert set(PPOPolicy(env, tmp_path / "model.zip")(observations)) == set(env.agents)
