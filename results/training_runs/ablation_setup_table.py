"""The table of the PPO set-up ablation (docs/training_results.md) from its leaderboard.json and run.json files:
per arm, bits / 100 m (budget) and collisions per episode of each seed, the paired difference
to the baseline arm, and the training rate.

    .venv/bin/python results/training_runs/ablation_setup_table.py results/training_runs/ablation_setup

The paired difference: per suite episode (entry, seed), the arm's mean over its two training
seeds minus the baseline arm's, then the mean over the episodes ± the 95 % Student-t half-width.
It pairs the same maps and seeds, so it measures how the arms differ on the suite; with two
training seeds per arm it says nothing about the spread between training runs (the per-seed
columns show that).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from scipy import stats

ARMS = [
    "baseline", "live_samples", "gamma_997", "log_std_m1", "attention", "big_batch", "normalize",
    "tracked_velocity", "budget_100", "relative_scale_150", "all", "machine_compute", "machine_compute_lr",
]  # fmt: skip
HEADLINE = "bits_per_100m_budget"


def mean_ci(values: list[float]) -> tuple[float, float]:
    mean = statistics.fmean(values)
    if len(values) < 2:
        return mean, math.nan
    return mean, stats.t.ppf(0.975, len(values) - 1) * statistics.stdev(values) / math.sqrt(len(values))


def by_episode(episodes: list[dict], key: str) -> dict[tuple[str, int], float]:
    return {(e["entry"], e["seed"]): float(e[key]) for e in episodes}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", type=Path, help="the ablation's logs: leaderboard/leaderboard.json, *_run.json")
    args = parser.parse_args()
    board = json.loads((args.folder / "leaderboard" / "leaderboard.json").read_text())
    episodes = board["episodes"]
    arms = [a for a in ARMS if f"ppo:{a}_s0" in episodes and f"ppo:{a}_s1" in episodes]

    def seed_mean(arm: str, key: str) -> dict[tuple[str, int], float]:
        first, second = (by_episode(episodes[f"ppo:{arm}_s{s}"], key) for s in (0, 1))
        return {k: (first[k] + second[k]) / 2 for k in first if k in second}

    base = seed_mean("baseline", HEADLINE)
    rate = {}
    print("| arm | bits / 100 m, seed 0 / 1 | paired Δ vs baseline (95 % CI) | ahead / behind | collisions / episode, seed 0 / 1 | agent-steps/s, seed 0 / 1 |")
    print("|---|---|---|---|---|---|")
    for arm in arms:
        cells = []
        for key in (HEADLINE, "collisions"):
            per_seed = [statistics.fmean(by_episode(episodes[f"ppo:{arm}_s{s}"], key).values()) for s in (0, 1)]
            cells.append(" / ".join(f"{v:.2f}" for v in per_seed))
        ours = seed_mean(arm, HEADLINE)
        diffs = [ours[k] - base[k] for k in base if k in ours]
        mean, half = mean_ci(diffs)
        ahead, behind = sum(d > 1e-9 for d in diffs), sum(d < -1e-9 for d in diffs)
        runs = [json.loads((args.folder / f"{arm}_s{s}_run.json").read_text()) for s in (0, 1)]
        rate[arm] = [r["agent_steps_per_s"] for r in runs]
        paired = "–" if arm == "baseline" else f"{mean:+.2f} ± {half:.2f}"
        counts = "–" if arm == "baseline" else f"{ahead} / {behind}"
        print(f"| {arm} | {cells[0]} | {paired} | {counts} | {cells[1]} | {rate[arm][0]:,.0f} / {rate[arm][1]:,.0f} |")
    for name in ("greedy", "apf_plus"):  # the leaderboard's "apf" is the stronger APF row, apf_plus
        if name in episodes:
            values = by_episode(episodes[name], HEADLINE)
            collisions = by_episode(episodes[name], "collisions")
            diffs = [values[k] - base[k] for k in base if k in values]
            mean, half = mean_ci(diffs)
            print(f"| {name} | {statistics.fmean(values.values()):.2f} | {mean:+.2f} ± {half:.2f} | – | "
                  f"{statistics.fmean(collisions.values()):.2f} | – |")  # fmt: skip


if __name__ == "__main__":
    main()
