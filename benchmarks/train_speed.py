"""Training throughput of SB3 PPO over ``UavSb3VecEnv``: agent-steps per wall-second end to end,
split into env stepping, rollout-side policy work (inference, buffer, callbacks) and
optimisation, beside the env-only rate, for several set-ups measured in the same run.

    .venv/bin/python benchmarks/train_speed.py                # every set-up, 2 interleaved rounds
    .venv/bin/python benchmarks/train_speed.py --rounds 3 --setups before after

Set-ups (all with the same network, MlpPolicy 64×64 (SB3's default) unless named ``entity``, and
the same PPO settings as the shipped run: ``n_steps=256``, ``batch_size=1024``, ``n_epochs=5``,
``gamma=0.99``, on paper_heterogeneous with ``max_steps=1500``):

- ``before``: ``baselines/ppo.py`` as it was: 16 worlds (32 sub-envs), the engine on every core,
  torch on its default thread count (one per core).
- ``torch1``: as ``before`` with torch and the engine on one thread each.
- ``after``: ``baselines/ppo.py`` now: 256 worlds (512 sub-envs) per batch step, torch and the
  engine on one thread each, Adam's multi-tensor (``foreach``) implementation (the same update).
- ``after_entity``: as ``after`` with the entity encoder (``uav_info_env.train.nets``, 64 wide).
- ``big_batch``: as ``after`` with the settings that use the machine: minibatches of 8,192,
  3 epochs, torch on 2 threads during the updates and 1 during the rollouts
  (``uav_info_env.train.sb3.UpdateThreads``; ``ppo.py --batch-size 8192 --n-epochs 3
  --torch-update-threads 2``).
- ``big_batch_1thread``: as ``big_batch`` with torch on 1 thread throughout (the minibatch size
  alone).
- ``big_batch_entity``: as ``big_batch`` with the entity encoder.
- ``big_batch_entity_1thread``: as ``big_batch_1thread`` with the entity encoder.
- ``machine``: minibatches of 16,384 and 2 epochs, torch on 2 threads during the updates, the
  engine on every core (``ppo.py --batch-size 16384 --n-epochs 2 --torch-update-threads 2
  --threads 0``).
- ``machine_entity``, ``machine_attention``: as ``machine`` with the entity encoder, deep-set or
  attention pooling (the imitation checkpoint's network; padded slots skipped).

Each measurement trains a fresh model for at least ``--agent-steps`` (whole rollouts), then steps
the same VecEnv alone for a quarter of those agent-steps from a reset (fixed actions) for the
env-only rate; "env share" is the time inside ``VecEnv.step`` during training over the
training wall time, and "env in training" the agent-steps per second of that time. The set-ups run interleaved, ``--rounds`` times,
and the table gives each one's median; speeds on a shared machine move 2-4×, so read the ratios
(per round, then the median).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("train", "torch", "stable_baselines3")

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.logger import Logger

from uav_info_env.cli import HelpFormatter
from uav_info_env.train.entity_layout import EntityLayout
from uav_info_env.train.nets import EntityExtractor
from uav_info_env.train.sb3 import UavSb3VecEnv, UpdateThreads

SCENARIO = "paper_heterogeneous"
PPO_SETTINGS = {"n_steps": 256, "batch_size": 1024, "n_epochs": 5, "gamma": 0.99}
SETUPS: dict[str, dict[str, Any]] = {
    "before": {"num_worlds": 16, "threads": 0, "torch_threads": None, "foreach": False, "policy": "mlp"},
    "torch1": {"num_worlds": 16, "threads": 1, "torch_threads": 1, "foreach": False, "policy": "mlp"},
    "after": {"num_worlds": 256, "threads": 1, "torch_threads": 1, "foreach": True, "policy": "mlp"},
    "after_entity": {"num_worlds": 256, "threads": 1, "torch_threads": 1, "foreach": True, "policy": "entity"},
    "big_batch": {"num_worlds": 256, "threads": 1, "torch_threads": 1, "foreach": True, "policy": "mlp",
                  "ppo": {"batch_size": 8192, "n_epochs": 3}, "update_threads": 2},
    "big_batch_1thread": {"num_worlds": 256, "threads": 1, "torch_threads": 1, "foreach": True, "policy": "mlp",
                          "ppo": {"batch_size": 8192, "n_epochs": 3}},
    "big_batch_entity": {"num_worlds": 256, "threads": 1, "torch_threads": 1, "foreach": True, "policy": "entity",
                         "ppo": {"batch_size": 8192, "n_epochs": 3}, "update_threads": 2},
    "big_batch_entity_1thread": {"num_worlds": 256, "threads": 1, "torch_threads": 1, "foreach": True,
                                 "policy": "entity", "ppo": {"batch_size": 8192, "n_epochs": 3}},
    "machine": {"num_worlds": 256, "threads": 0, "torch_threads": 1, "foreach": True, "policy": "mlp",
                "ppo": {"batch_size": 16384, "n_epochs": 2}, "update_threads": 2},
    "machine_entity": {"num_worlds": 256, "threads": 0, "torch_threads": 1, "foreach": True, "policy": "entity",
                       "ppo": {"batch_size": 16384, "n_epochs": 2}, "update_threads": 2},
    "machine_attention": {"num_worlds": 256, "threads": 0, "torch_threads": 1, "foreach": True,
                          "policy": "entity", "pooling": "attention",
                          "ppo": {"batch_size": 16384, "n_epochs": 2}, "update_threads": 2},
}  # fmt: skip


class Timed:
    """Accumulates the wall time of calls to ``obj.name``."""

    def __init__(self, obj: Any, name: str) -> None:
        self.seconds = 0.0
        inner = getattr(obj, name)

        def timed(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - start

        setattr(obj, name, timed)


def env_only_rate(env: UavSb3VecEnv, agent_steps: int) -> float:
    """Agent-steps/s of ``env.step`` alone from a reset, fixed actions (uniform in ±0.3 per sub-env)."""
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, size=(env.num_envs, 4)).astype(np.float32)
    env.reset()
    steps = max(agent_steps // env.num_envs, 20)
    start = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
    return steps * env.num_envs / (time.perf_counter() - start)


def measure(name: str, agent_steps: int) -> dict[str, Any]:
    setup = SETUPS[name]
    default_threads = torch.get_num_threads()
    if setup["torch_threads"] is not None:
        torch.set_num_threads(setup["torch_threads"])
    try:
        env = UavSb3VecEnv(SCENARIO, setup["num_worlds"], seed=0, threads=setup["threads"], max_steps=1500)
        policy_kwargs: dict[str, Any] = {}
        if setup["foreach"]:
            policy_kwargs["optimizer_kwargs"] = {"foreach": True}
        if setup["policy"] == "entity":
            layout = EntityLayout.of_observation(env.env.scenario)
            policy_kwargs["features_extractor_class"] = EntityExtractor
            policy_kwargs["features_extractor_kwargs"] = {"layout": layout, "pooling": setup.get("pooling", "deepset")}
        settings = {**PPO_SETTINGS, **setup.get("ppo", {})}
        model = PPO("MlpPolicy", env, seed=0, device="cpu", policy_kwargs=policy_kwargs, **settings)
        model.set_logger(Logger(folder=None, output_formats=[]))  # no SB3-* folder in the temp folder
        rollout = PPO_SETTINGS["n_steps"] * env.num_envs
        total = max(agent_steps // rollout, 1) * rollout
        env_time = Timed(env, "step_wait")
        async_time = Timed(env, "step_async")
        train_time = Timed(model, "train")
        start = time.perf_counter()
        callback = UpdateThreads(setup["update_threads"]) if "update_threads" in setup else None
        model.learn(total, callback=callback)
        wall = time.perf_counter() - start
        env_s = env_time.seconds + async_time.seconds
        result = {
            "setup": name,
            **setup,
            "sub_envs": env.num_envs,
            "agent_steps": int(model.num_timesteps),
            "wall_s": round(wall, 2),
            "train_agent_steps_per_s": round(model.num_timesteps / wall),
            "env_share": round(env_s / wall, 3),
            "optimisation_share": round(train_time.seconds / wall, 3),
            "rollout_policy_share": round((wall - env_s - train_time.seconds) / wall, 3),
            "env_in_training_agent_steps_per_s": round(model.num_timesteps / env_s),
            "env_only_agent_steps_per_s": round(env_only_rate(env, total // 4)),
        }
        env.close()
        return result
    finally:
        torch.set_num_threads(default_threads)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--agent-steps", type=int, default=65_536, help="at least this many per measurement")
    parser.add_argument("--rounds", type=int, default=2, help="rounds")
    parser.add_argument("--setups", nargs="+", default=list(SETUPS), choices=list(SETUPS), help="setups")
    parser.add_argument("--json", help="write every measurement here too")
    args = parser.parse_args()
    runs: list[dict[str, Any]] = []
    for round_ in range(args.rounds):
        for name in args.setups:
            runs.append({"round": round_, **measure(name, args.agent_steps)})
            print(json.dumps(runs[-1]), flush=True)
    median = {
        name: {key: statistics.median(r[key] for r in runs if r["setup"] == name) for key in MEDIAN_KEYS}
        for name in args.setups
    }
    print(
        "| set-up | sub-envs | train agent-steps/s | env in training | env alone | env share "
        "| optimisation | rollout policy |"
    )
    print("|" + "---|" * 8)
    for name in args.setups:
        m = median[name]
        print(
            f"| {name} | {SETUPS[name]['num_worlds'] * 2} | {m['train_agent_steps_per_s']:,.0f} | "
            f"{m['env_in_training_agent_steps_per_s']:,.0f} | {m['env_only_agent_steps_per_s']:,.0f} | "
            f"{100 * m['env_share']:.0f} % | "
            f"{100 * m['optimisation_share']:.0f} % | {100 * m['rollout_policy_share']:.0f} % |"
        )
    base = args.setups[0]
    for name in args.setups[1:]:
        ratios = [
            next(r for r in runs if r["round"] == k and r["setup"] == name)["train_agent_steps_per_s"]
            / next(r for r in runs if r["round"] == k and r["setup"] == base)["train_agent_steps_per_s"]
            for k in range(args.rounds)
        ]
        print(f"{name} / {base}: {statistics.median(ratios):.2f}x (per round: {', '.join(f'{x:.2f}' for x in ratios)})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(runs, f, indent=1)


MEDIAN_KEYS = (
    "train_agent_steps_per_s",
    "env_in_training_agent_steps_per_s",
    "env_only_agent_steps_per_s",
    "env_share",
    "optimisation_share",
    "rollout_policy_share",
)


if __name__ == "__main__":
    main()
