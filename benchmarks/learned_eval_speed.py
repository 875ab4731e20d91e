"""The leaderboard's play of a learned checkpoint, batched (an entry's seeds side by side, one
forward pass per step) against one episode at a time, in the same run: wall and CPU time of
each, and the largest difference between their episodes' metrics.

    .venv/bin/python benchmarks/learned_eval_speed.py docs/checkpoints/generalist_entity_s0.zip \\
        --entries paper_heterogeneous procedural_4uav --seeds-per-entry 5
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import torch

from uav_info_env.cli import HelpFormatter

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "baselines"))
import leaderboard as lb  # noqa: E402


def timed(suite: dict, policies: list, seeds: int, max_steps: int | None, batched: bool) -> tuple[dict, float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    results, _ = lb.evaluate(suite, policies, seeds, max_steps, batched_learned=batched)
    return results, time.perf_counter() - wall, time.process_time() - cpu


def largest_difference(a: list[dict], b: list[dict]) -> float:
    """The largest relative difference between the two runs' numeric metrics (NaN = NaN)."""
    worst = 0.0
    for x, y in zip(a, b):
        for key, value in x.items():
            values = value if isinstance(value, list) else [value]
            others = y[key] if isinstance(y[key], list) else [y[key]]
            for u, v in zip(values, others):
                if isinstance(u, (int, float)) and not (math.isnan(u) and math.isnan(v)):
                    worst = max(worst, abs(u - v) / max(abs(u), abs(v), 1e-12))
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("checkpoint", help="PPO checkpoint (.zip)")
    parser.add_argument("--suite", type=Path, default=lb.DEFAULT_SUITE, help="the suite (TOML)")
    parser.add_argument("--entries", nargs="+", default=None, help="entry names (None: all)")
    parser.add_argument("--seeds-per-entry", type=int, default=5, help="the first K seeds of each entry")
    parser.add_argument("--max-steps", type=int, default=None, help="cap the step limits (None: the suite's)")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads")
    parser.add_argument("--json", type=Path, help="write the figures here too")
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    suite = lb.load_suite(args.suite)
    if args.entries:
        suite["entries"] = [e for e in suite["entries"] if e["name"] in args.entries]
    policies = [(f"ppo:{Path(args.checkpoint).stem}", args.checkpoint)]
    batched, batched_wall, batched_cpu = timed(suite, policies, args.seeds_per_entry, args.max_steps, True)
    sequential, seq_wall, seq_cpu = timed(suite, policies, args.seeds_per_entry, args.max_steps, False)
    name = policies[0][0]
    report = {
        "episodes": len(batched[name]),
        "batched_wall_s": round(batched_wall, 1),
        "batched_cpu_s": round(batched_cpu, 1),
        "sequential_wall_s": round(seq_wall, 1),
        "sequential_cpu_s": round(seq_cpu, 1),
        "speed_up_wall": round(seq_wall / batched_wall, 2),
        "speed_up_cpu": round(seq_cpu / batched_cpu, 2),
        "largest_relative_difference": largest_difference(batched[name], sequential[name]),
        "bits_per_100m_budget": [
            (e["entry"], e["seed"], e["bits_per_100m_budget"], s["bits_per_100m_budget"])
            for e, s in zip(batched[name], sequential[name])
        ],
    }
    print(json.dumps(report, indent=1))
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
