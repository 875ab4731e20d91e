"""What baselines/ppo.py writes while it trains: the evaluation against the APF planner
(``eval.csv``, a checkpoint each time), each update's statistics (``updates.csv``) and the
learning curve."""

from __future__ import annotations

import argparse
import csv
import importlib.util
import math
import statistics
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

import uav_info_env as uie
from baselines.checkpoints import save_atomically
from uav_info_env.train.sb3 import PPOPolicy
from uav_info_env.train.warmup import CriticWarmup

EVAL_FIELDS = [
    "agent_steps",
    "wall_s",
    "ppo_entropy_removed_bits",
    "ppo_entropy_removed_sd",
    "apf_entropy_removed_bits",
    "train_episode_return",
]


def entropy_removed(scenario: Any, make_policy: Any, seed: int, max_steps: int | None) -> float:
    """Bits of global entropy one episode of ``make_policy(env)`` removes (ParallelEnv)."""
    env = uie.parallel_env(scenario=scenario, max_steps=max_steps)
    policy = make_policy(env)
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    start = env.metrics()["global_entropy"]
    while env.agents:
        observations, *_ = env.step(policy(observations))
    removed = start - env.metrics()["global_entropy"]
    env.close()
    return removed


def evaluate(scenario: Any, make_policy: Any, seeds: list[int], max_steps: int | None) -> list[float]:
    return [entropy_removed(scenario, make_policy, s, max_steps) for s in seeds]


class EvalAgainstApf(BaseCallback):
    """Every ``every`` agent-steps: checkpoint, evaluate, append a row to ``eval.csv``."""

    def __init__(self, args: argparse.Namespace, apf_level: float, started: float, done: int = 0) -> None:
        """``done``: agent-steps already trained (a resumed run appends to its ``eval.csv``)."""
        super().__init__()
        self.args = args
        self.apf_level = apf_level
        self.started = started
        self.next_eval = (done // args.eval_every + 1) * args.eval_every
        self.last_eval = done if done else -1
        self.csv_path = args.out / "eval.csv"
        if not done:
            with open(self.csv_path, "w", newline="") as f:
                csv.writer(f).writerow(EVAL_FIELDS)

    def _on_training_start(self) -> None:
        # A run started from trained weights (--init-from) puts their level on the curve first.
        if self.last_eval < 0 and self.args.init_from is not None:
            self.evaluate_now()

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next_eval:
            self.next_eval += self.args.eval_every
            self.evaluate_now()
        return True

    def evaluate_now(self) -> None:
        args = self.args
        # The model's count: after a rollout it may be below the callback's copy (LivePPO takes
        # a step's dead samples off after the callbacks have seen it).
        self.num_timesteps = self.model.num_timesteps
        self.last_eval = self.num_timesteps
        save_atomically(self.model, args.out / "checkpoints" / f"ppo_{self.num_timesteps}.zip")
        removed = evaluate(
            args.scenario, lambda env: PPOPolicy(env, self.model), args.eval_seed_list, args.eval_max_steps
        )
        returns = [info["r"] for info in self.model.ep_info_buffer]
        row = [
            self.num_timesteps,
            round(time.perf_counter() - self.started, 1),
            statistics.fmean(removed),
            statistics.stdev(removed) if len(removed) > 1 else 0.0,
            self.apf_level,
            statistics.fmean(returns) if returns else math.nan,
        ]
        with open(self.csv_path, "a", newline="") as f:
            csv.writer(f).writerow(row)
        if self.logger is not None:
            self.logger.record("eval/entropy_removed_bits", row[2])
            self.logger.record("eval/apf_entropy_removed_bits", self.apf_level)
        print(
            f"[eval] {self.num_timesteps} agent-steps, {row[1]:.0f} s since this session started (wall, the "
            f"APF reference included): PPO removes {row[2]:.2f} bits "
            f"per episode (APF {self.apf_level:.2f}), train return {row[5]:.3g}",
            flush=True,
        )


UPDATE_FIELDS = ["agent_steps", "actor_frozen", "learning_rate", "value_loss", "explained_variance",
                 "approx_kl", "clip_fraction", "policy_gradient_loss", "std", "anchor_kl"]  # fmt: skip


class UpdateLog(BaseCallback):
    """Appends each PPO update's statistics (SB3's ``train/*`` log values) to ``updates.csv``:
    read when the next rollout starts and at the end, before the logger drops them."""

    def __init__(self, path: Path, warmup: CriticWarmup, append: bool) -> None:
        super().__init__()
        self.path, self.warmup = path, warmup
        if not append:
            with open(path, "w", newline="") as f:
                csv.writer(f).writerow(UPDATE_FIELDS)

    def _write(self) -> None:
        values = self.logger.name_to_value
        if "train/value_loss" not in values:
            return
        row = [self.model.num_timesteps, int(self.warmup.frozen)]
        row += [values.get(f"train/{name}", math.nan) for name in UPDATE_FIELDS[2:]]
        with open(self.path, "a", newline="") as f:
            csv.writer(f).writerow(row)
        values.pop("train/value_loss")

    def _on_rollout_start(self) -> None:
        self._write()

    def _on_training_end(self) -> None:
        self._write()

    def _on_step(self) -> bool:
        return True


def plot_learning_curve(csv_path: Path, png_path: Path, scenario: str, apf_level: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["agent_steps"]) for r in rows]
    mean = [float(r["ppo_entropy_removed_bits"]) for r in rows]
    sd = [float(r["ppo_entropy_removed_sd"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    ax.plot(steps, mean, marker="o", label="PPO (deterministic)")
    ax.fill_between(steps, [m - s for m, s in zip(mean, sd)], [m + s for m, s in zip(mean, sd)], alpha=0.2)
    ax.axhline(apf_level, color="tab:red", linestyle="--", label="APF planner")
    ax.set_xlabel("agent-steps")
    ax.set_ylabel("entropy removed per episode (bits)")
    ax.set_title(f"PPO on {scenario} (eval seeds, ± 1 sd)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path)
    plt.close(fig)


def progress_bar_available() -> bool:
    """SB3's progress bar needs tqdm and rich."""
    return all(importlib.util.find_spec(m) is not None for m in ("tqdm", "rich"))
