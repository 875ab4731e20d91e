"""Rank policies on the versioned benchmark suite and write LEADERBOARD.md and a JSON file.

    .venv/bin/python baselines/leaderboard.py                      # random, greedy, APF
    .venv/bin/python baselines/leaderboard.py --ppo out/ppo/model.zip
    .venv/bin/python baselines/leaderboard.py --seeds-per-entry 1  # quick check (CI does this)

Every policy plays every (entry, seed) of the suite file through the same ParallelEnv API.
Per policy, the mean and 95 % confidence interval (Student t) over all episodes of: entropy
removed (bits and % of the initial entropy), classification accuracy (MAP class = truth), time to
90 % of the entropy the episode removes, distance flown (sum over UAVs), collisions, and the
episode return (sum over agents), plus entropy removed per 100 m flown.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

import uav_info_env as uie

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SUITE = ROOT / "baselines" / "suite_v0.toml"

# Two-sided 95 % Student t quantiles t_{0.975, df} for df = 1..30; beyond, the normal's 1.96.
T_975 = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
]  # fmt: skip

METRICS = [
    ("entropy_removed_bits", "entropy removed (bits)"),
    ("entropy_removed_pct", "entropy removed (%)"),
    ("accuracy", "accuracy"),
    ("time_to_90pct_s", "time to 90 % (s)"),
    ("distance_m", "distance (m)"),
    ("bits_per_100m", "bits / 100 m"),
    ("collisions", "collisions"),
    ("episode_return", "return"),
]


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of its 95 % confidence interval (0 for a single value)."""
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return math.nan, math.nan
    mean = statistics.fmean(finite)
    if len(finite) < 2:
        return mean, 0.0
    df = len(finite) - 1
    t = T_975[df - 1] if df <= len(T_975) else 1.96
    return mean, t * statistics.stdev(finite) / math.sqrt(len(finite))


def load_suite(path: Path) -> dict:
    with open(path, "rb") as f:
        suite = tomllib.load(f)
    for i, entry in enumerate(suite.get("entries", [])):
        if ("scenario" in entry) == ("generate" in entry):
            raise uie.ScenarioError(f"entries[{i}]: give exactly one of 'scenario' or 'generate'")
    return suite


def scenario_of(entry: dict):
    if "generate" in entry:
        return uie.generate_scenario(**entry["generate"])
    return uie.load_scenario(entry["scenario"])


def make_policy(name: str, env, checkpoint: str | None):
    if name == "random":
        return uie.RandomPolicy(env)
    if name == "greedy":
        return uie.GreedyPolicy(env)
    if name == "apf":
        return uie.APFPolicy(env)
    if name.startswith("ppo"):
        from uav_info_env.sb3 import PPOPolicy

        return PPOPolicy(env, checkpoint)
    raise ValueError(f"policy: unknown policy {name!r}")


def run_episode(env, policy, seed: int) -> dict:
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    start = env.metrics()
    trace = [(0.0, start["global_entropy"])]
    episode_return = 0.0
    while env.agents:
        actions = policy(observations)
        observations, rewards, _, _, _ = env.step(actions)
        episode_return += float(sum(rewards.values()))
        m = env.metrics()
        trace.append((m["time"], m["global_entropy"]))
    end = env.metrics()
    removed = start["global_entropy"] - end["global_entropy"]
    t90 = math.nan
    if removed > 0:
        goal = start["global_entropy"] - 0.9 * removed
        t90 = next(t for t, h in trace if h <= goal + 1e-12)
    distance = float(np.sum(end["distance_per_uav"]))
    return {
        "entropy_removed_bits": removed,
        "entropy_removed_pct": 100.0 * removed / start["global_entropy"]
        if start["global_entropy"] > 0
        else math.nan,
        "accuracy": end["accuracy"],
        "time_to_90pct_s": t90,
        "distance_m": distance,
        "bits_per_100m": 100.0 * removed / distance if distance > 0 else math.nan,
        "collisions": float(end["collisions"]),
        "episode_return": episode_return,
    }


def progress(done: int, total: int, label: str, started: float) -> None:
    width = 30
    filled = int(width * done / max(total, 1))
    elapsed = time.perf_counter() - started
    eta = elapsed / done * (total - done) if done else 0.0
    sys.stderr.write(
        f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label:<40.40} "
        f"{elapsed:6.0f}s elapsed, ~{eta:5.0f}s left"
    )
    sys.stderr.flush()


def evaluate(suite: dict, policies: list[tuple[str, str | None]], seeds_per_entry: int | None):
    entries = suite["entries"]
    jobs = [
        (name, ckpt, entry, seed)
        for name, ckpt in policies
        for entry in entries
        for seed in entry["seeds"][:seeds_per_entry]
    ]
    results: dict[str, list[dict]] = {name: [] for name, _ in policies}
    started = time.perf_counter()
    for done, (name, ckpt, entry, seed) in enumerate(jobs, 1):
        env = uie.parallel_env(scenario=scenario_of(entry), max_steps=entry["max_steps"])
        policy = make_policy(name, env, ckpt)
        episode = run_episode(env, policy, seed)
        episode.update(entry=entry["name"], seed=seed)
        results[name].append(episode)
        env.close()
        progress(done, len(jobs), f"{name} on {entry['name']} seed {seed}", started)
    sys.stderr.write("\n")
    return results


def summarise(results: dict[str, list[dict]]) -> dict[str, dict[str, tuple[float, float]]]:
    return {
        name: {key: mean_ci([e[key] for e in episodes]) for key, _ in METRICS}
        for name, episodes in results.items()
    }


def markdown(suite: dict, summary: dict, episodes: int) -> str:
    header = "| policy | " + " | ".join(label for _, label in METRICS) + " |"
    rule = "|---" * (len(METRICS) + 1) + "|"
    lines = [
        f"# Leaderboard (suite {suite['version']})",
        "",
        f"Mean ± 95 % CI over {episodes} episodes per policy "
        f"({len(suite['entries'])} suite entries). Written by `baselines/leaderboard.py`.",
        "",
        header,
        rule,
    ]
    for name, stats in summary.items():
        cells = []
        for key, _ in METRICS:
            mean, half = stats[key]
            cells.append("–" if math.isnan(mean) else f"{mean:.3g} ± {half:.2g}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--suite", type=Path, default=DEFAULT_SUITE)
    parser.add_argument("--policies", default="random,greedy,apf")
    parser.add_argument("--ppo", action="append", default=[], help="PPO checkpoint (.zip); repeatable")
    parser.add_argument("--seeds-per-entry", type=int, default=None)
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "leaderboard")
    args = parser.parse_args(argv)

    suite = load_suite(args.suite)
    policies: list[tuple[str, str | None]] = [(p, None) for p in args.policies.split(",") if p]
    policies += [(f"ppo:{Path(c).stem}", c) for c in args.ppo]
    results = evaluate(suite, policies, args.seeds_per_entry)
    summary = summarise(results)
    episodes = len(next(iter(results.values()))) if results else 0

    args.out.mkdir(parents=True, exist_ok=True)
    text = markdown(suite, summary, episodes)
    (args.out / "LEADERBOARD.md").write_text(text)
    (args.out / "leaderboard.json").write_text(
        json.dumps({"suite": suite["version"], "summary": summary, "episodes": results}, indent=1)
    )
    print(text)
    print(f"wrote {args.out / 'LEADERBOARD.md'} and {args.out / 'leaderboard.json'}")


if __name__ == "__main__":
    main()
