"""baselines/ppo.py on a tiny budget: it writes a checkpoint the leaderboard's PPOPolicy loads,
an evaluation CSV whose APF level is what the APF planner removes on the same seeds (replayed
here through the ParallelEnv), the learning-curve PNG and the budget."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from baseline_scripts import load_baseline

import uav_info_env as uie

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
            # Every sample counted, so that the evaluations fall on whole rollouts (256, 512).
            "--dead-uav-samples", "include",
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

    from uav_info_env.train.sb3 import PPOPolicy

    # 12 target slots: the checkpoint also plays paper_single (10 targets, 1 UAV) with 12 slots.
    for name in ("paper_heterogeneous", "paper_single"):
        env = uie.parallel_env(name, max_steps=3, observation__target_slots=12)
        observations, _ = env.reset(seed=0)
        assert set(PPOPolicy(env, tmp_path / "model.zip")(observations)) == set(env.agents)


@pytest.mark.slow
def test_a_config_run_resumes_from_its_checkpoint_and_plays_every_layout(tmp_path: Path) -> None:
    """A ctde run over two scenarios from a config file, stopped at 512 agent-steps and resumed to
    1024: the evaluations continue the same eval.csv, run.json counts both sessions, and the
    checkpoint plays a scenario it was not trained on, with that scenario's own layout."""
    config = tmp_path / "run.toml"
    config.write_text(
        'scenario = "paper_heterogeneous"\npolicy = "ctde"\nentity_hidden = 16\nmax_steps = 40\n'
        "n_steps = 32\nbatch_size = 64\nn_epochs = 1\neval_every = 256\neval_seeds = 1\n"
        '[[parts]]\nscenario = "paper_heterogeneous"\nnum_worlds = 2\n'
        "[[parts]]\ngenerate = { num_uavs = 3, num_targets = 7, seed = 9 }\nnum_worlds = 2\n"
    )
    script = load_baseline("ppo")
    common = ["--config", str(config), "--seed", "3", "--out", str(tmp_path / "run"), "--no-progress"]
    script.main([*common, "--total-timesteps", "512"])
    first_rows = (tmp_path / "run" / "eval.csv").read_text()
    stopped = json.loads((tmp_path / "run" / "run.json").read_text())["agent_steps"]
    assert stopped >= 512
    script.main([*common, "--total-timesteps", "1024", "--resume"])
    rows = (tmp_path / "run" / "eval.csv").read_text()
    assert rows.startswith(first_rows)  # appended to, not restarted
    with open(tmp_path / "run" / "eval.csv", newline="") as f:
        steps = [int(r["agent_steps"]) for r in csv.DictReader(f)]
    assert steps == sorted(set(steps)) and steps[-1] >= 1024 and any(s > stopped for s in steps)
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert [(s["from_agent_steps"], s["to_agent_steps"]) for s in run["sessions"]] == [
        (0, stopped),
        (stopped, run["agent_steps"]),
    ]
    assert run["policy"] == "ctde" and run["options"]["entity_hidden"] == 16 and run["sub_envs"] == 2 * 2 + 2 * 3

    from uav_info_env.train.sb3 import PPOPolicy

    env = uie.parallel_env("paper_single", max_steps=3)  # 1 UAV, 10 targets: neither part's layout
    observations, _ = env.reset(seed=0)
    assert set(PPOPolicy(env, tmp_path / "run" / "model.zip")(observations)) == set(env.agents)


def test_a_config_file_with_an_unknown_option_is_refused(tmp_path: Path) -> None:
    config = tmp_path / "bad.toml"
    config.write_text("total_timestep = 10\n")
    with pytest.raises(SystemExit):
        load_baseline("ppo").main(["--config", str(config)])


def test_resume_skips_a_damaged_newest_checkpoint(tmp_path: Path) -> None:
    """A run killed while saving its newest checkpoint leaves half of it: --resume warns, names
    it and continues from the newest intact one, and the logs hold each evaluation once. A run
    that does not resume first replaces an earlier run's checkpoints."""
    script = load_baseline("ppo")
    common = [
        "--scenario", "paper_heterogeneous", "--num-worlds", "2", "--n-steps", "64", "--batch-size", "64",
        "--n-epochs", "1", "--max-steps", "60", "--eval-every", "256", "--eval-seeds", "1",
        "--out", str(tmp_path), "--no-progress", "--dead-uav-samples", "include",
    ]  # fmt: skip
    # An earlier run's checkpoint in the folder: the fresh run replaces it.
    (tmp_path / "checkpoints").mkdir()
    (tmp_path / "checkpoints" / "ppo_100000.zip").write_bytes(b"an earlier run")
    script.main([*common, "--total-timesteps", "512"])
    assert sorted(p.name for p in (tmp_path / "checkpoints").iterdir()) == ["ppo_256.zip", "ppo_512.zip"]
    newest = tmp_path / "checkpoints" / "ppo_512.zip"
    data = newest.read_bytes()
    newest.write_bytes(data[: len(data) // 2])
    with pytest.warns(UserWarning, match="ppo_512.zip is damaged"):
        script.main([*common, "--total-timesteps", "512", "--resume"])
    run = json.loads((tmp_path / "run.json").read_text())
    assert [(s["from_agent_steps"], s["to_agent_steps"]) for s in run["sessions"]] == [(0, 256), (256, 512)]
    with open(tmp_path / "eval.csv", newline="") as f:
        assert [int(r["agent_steps"]) for r in csv.DictReader(f)] == [256, 512]
    from stable_baselines3 import PPO

    assert PPO.load(newest, device="cpu").num_timesteps == 512  # saved again, whole
