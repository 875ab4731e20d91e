"""What a UAV of a large team cannot see of its teammates, and whether more teammate slots help.

    .venv/bin/python results/analyses/teammate_visibility.py --entry procedural_8uav --seeds 0 1 2
        --checkpoint results/checkpoints/dagger_entity_r2_s0.zip --out results/analyses/teammates_8uav.json

For every step of the informative greedy's episodes on a suite v1 entry it counts, per flying UAV,
its flying teammates and how many of them fall outside the observation's ``uav_slots`` (the
nearest ``uav_slots`` teammates are observed; the rest are not in the observation at all). It then
plays the checkpoint (an entity-encoder policy, which plays any slot count) on the same seeds
with the scenario's ``uav_slots`` and with one slot per teammate, and reports bits / 100 m of the
leaderboard's distance budget for both (paired by seed).
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import numpy as np
import tomllib

ROOT = Path(__file__).resolve().parents[2]
import uav_info_env as uie  # noqa: E402
from uav_info_env import suite as lb  # noqa: E402
from uav_info_env.cli import HelpFormatter  # noqa: E402


def hidden_teammates(scenario, seed: int, max_steps: int) -> tuple[float, float]:
    """Mean flying teammates per flying UAV and mean hidden (outside the slots) per step."""
    env = uie.parallel_env(scenario=scenario, max_steps=max_steps)
    policy = uie.InformativeGreedyPolicy(env)
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    slots = env.scenario.to_dict()["observation"]["uav_slots"]
    mates, hidden = [], []
    while env.agents:
        alive = int(np.sum(env.world.alive()))
        for _ in range(alive):
            mates.append(alive - 1)
            hidden.append(max(0, alive - 1 - slots))
        observations, *_ = env.step(policy(observations))
    return statistics.fmean(mates), statistics.fmean(hidden)


def bits_per_100m(scenario, checkpoint: str, seed: int, max_steps: int, **overrides) -> float:
    env = uie.parallel_env(scenario=scenario, max_steps=max_steps, **overrides)
    from uav_info_env.benchmark.play import run_episode
    from uav_info_env.train.sb3 import PPOPolicy

    metrics = run_episode(env, PPOPolicy(env, checkpoint), seed)
    return metrics["bits_per_100m_budget"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument(
        "--suite", type=Path, default=ROOT / "uav_info_env" / "benchmark" / "suites" / "v1.toml", help="suite file"
    )
    parser.add_argument("--entry", default="procedural_8uav", help="suite entry (a generated scenario)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="episode seeds")
    parser.add_argument(
        "--checkpoint",
        default=str(ROOT / "results" / "checkpoints" / "dagger_entity_r2_s0.zip"),
        help="entity-encoder checkpoint to play",
    )
    parser.add_argument("--max-steps", type=int, default=None, help="episode limit (default: the entry's)")
    parser.add_argument("--out", type=Path, default=None, help="write the figures as JSON here")
    args = parser.parse_args()
    entries = {e["name"]: e for e in tomllib.loads(args.suite.read_text())["entries"]}
    entry = entries[args.entry]
    limit = args.max_steps or entry.get("max_steps", 1200)
    scenario = lb.scenario_of(entry)
    num_uavs = len(scenario.to_dict()["uavs"])
    slots = scenario.to_dict()["observation"]["uav_slots"]
    seen = [hidden_teammates(scenario, s, limit) for s in args.seeds]
    default = [bits_per_100m(scenario, args.checkpoint, s, limit) for s in args.seeds]
    wide = [bits_per_100m(scenario, args.checkpoint, s, limit, observation__uav_slots=num_uavs - 1) for s in args.seeds]
    diff = [w - d for w, d in zip(wide, default)]
    result = {
        "entry": args.entry,
        "seeds": args.seeds,
        "num_uavs": num_uavs,
        "uav_slots": slots,
        "teammates_per_uav_step": statistics.fmean(m for m, _ in seen),
        "hidden_teammates_per_uav_step": statistics.fmean(h for _, h in seen),
        "checkpoint": Path(args.checkpoint).name,
        "bits_per_100m_default_slots": default,
        f"bits_per_100m_{num_uavs - 1}_slots": wide,
        "paired_difference_mean": statistics.fmean(diff),
        "paired_difference_sd": statistics.stdev(diff) if len(diff) > 1 else 0.0,
    }
    print(json.dumps(result, indent=2))
    if args.out is not None:
        args.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
