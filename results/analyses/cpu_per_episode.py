"""CPU seconds per episode of board policies on the same suite episodes, measured in one process.

    .venv/bin/python results/analyses/cpu_per_episode.py \
        --policy lookahead --policy informative_greedy --policy results/checkpoints/dagger_lookahead_velocity_s0.zip \
        --seeds 0,1,2,3 --side-by-side --out cpu.json

Each (entry, seed group) is played by every policy in turn, as the leaderboard plays it
(``play_entry``: the group's seeds side by side with ``--side-by-side``, one forward pass per step
for a learned policy; otherwise one seed at a time), and the process CPU time of each play is
recorded, so the policies' costs are interleaved and compared under the same load. Torch runs on
one thread. Writes per policy the mean CPU and wall seconds per episode, and every play's times
and headlines.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from uav_info_env import UavInfoError
from uav_info_env.benchmark.play import play_entry
from uav_info_env.benchmark.specs import open_policy
from uav_info_env.cli import HelpFormatter
from uav_info_env.suite import load_suite, select


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--policy", action="append", required=True, help="a board policy spec (repeatable)")
    parser.add_argument("--seeds", default="0", help="comma-separated seeds of every entry")
    parser.add_argument("--entries", default=None, help="comma-separated entries (default: all of suite v2)")
    parser.add_argument("--side-by-side", action="store_true", help="play an entry's seeds together, as the board")
    parser.add_argument("--out", type=Path, required=True, help="JSON output")
    args = parser.parse_args()
    import torch  # only to run: --help works without the training extra

    torch.set_num_threads(1)
    try:  # a bad seed, entry or policy is one line and exit 2, before any play
        entries = select(load_suite(), args.entries, args.seeds)["entries"]
        policies = [open_policy(spec, spec) for spec in args.policy]
    except UavInfoError as error:
        parser.error(str(error))
    seeds = list(entries[0]["seeds"])
    groups = [seeds] if args.side_by_side else [[s] for s in seeds]
    cpu = dict.fromkeys(args.policy, 0.0)
    wall = dict.fromkeys(args.policy, 0.0)
    plays = []
    for entry in entries:
        for group in groups:
            for spec, policy in zip(args.policy, policies):
                started_cpu, started_wall = time.process_time(), time.perf_counter()
                episodes = play_entry(policy, entry, group)
                spent_cpu, spent_wall = time.process_time() - started_cpu, time.perf_counter() - started_wall
                cpu[spec] += spent_cpu
                wall[spec] += spent_wall
                plays.append({"policy": spec, "entry": entry["name"], "seeds": group, "cpu_s": spent_cpu,
                              "wall_s": spent_wall, "headline": [e["budget_removed_pct"] for e in episodes]})  # fmt: skip
                print(f"{spec} {entry['name']} {group}: cpu {spent_cpu:.2f} s, wall {spent_wall:.2f} s", flush=True)
    count = len(entries) * len(seeds)
    summary = {
        spec: {"episodes": count, "cpu_s_per_episode": cpu[spec] / count, "wall_s_per_episode": wall[spec] / count}
        for spec in args.policy
    }
    print(json.dumps(summary, indent=1))
    args.out.write_text(json.dumps({"side_by_side": args.side_by_side, "summary": summary, "plays": plays}, indent=1))


if __name__ == "__main__":
    main()
