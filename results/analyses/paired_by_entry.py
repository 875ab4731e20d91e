"""Per suite entry, one policy's headline minus another's, paired by seed, from a leaderboard.json.

    .venv/bin/python results/analyses/paired_by_entry.py out/leaderboard/leaderboard.json \
        ppo:dagger_velocity_entity_r4_s2 greedy

Prints, per entry, both policies' mean headline (% of the initial entropy removed within the
budget) and the paired difference (mean ± 95 % CI, Student t, over the seeds both played) with
how many seeds the first policy is ahead in; then the same over all pairs (as the leaderboard's
paired table). ``--key`` picks another episode metric.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from uav_info_env.benchmark.board import paired_values
from uav_info_env.benchmark.stats import mean_ci
from uav_info_env.cli import HelpFormatter  # noqa: E402


def pairs(episodes: dict[str, list[dict]], a: str, b: str, key: str) -> dict[str, list[tuple[float, float]]]:
    """entry -> [(a's value, b's value)] over the seeds both played (the leaderboard's pairing),
    in suite order."""
    out: dict[str, list[tuple[float, float]]] = {}
    for entry, mine, theirs in paired_values(episodes[a], episodes[b], key):
        out.setdefault(entry, []).append((mine, theirs))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("leaderboard", type=Path, help="a leaderboard.json holding both policies' episodes")
    parser.add_argument("a", help="policy name as in the leaderboard (e.g. ppo:NAME)")
    parser.add_argument("b", help="the policy it is compared with")
    parser.add_argument("--key", default="budget_removed_pct", help="episode metric")
    args = parser.parse_args()
    episodes = json.loads(args.leaderboard.read_text())["episodes"]
    for name in (args.a, args.b):
        if name not in episodes:
            parser.error(f"{name!r} is not in {args.leaderboard}; it holds {sorted(episodes)}")
    every = []
    print(f"| entry | {args.a} | {args.b} | paired difference | ahead |")
    print("|---|---:|---:|---:|---:|")
    for entry, values in pairs(episodes, args.a, args.b, args.key).items():
        diffs = [x - y for x, y in values]
        every += diffs
        m, ci = mean_ci(diffs)
        mine, theirs = statistics.fmean(x for x, _ in values), statistics.fmean(y for _, y in values)
        print(
            f"| {entry} | {mine:.1f} | {theirs:.1f} | {m:+.2f} ± {ci:.2f} | {sum(d > 0 for d in diffs)} of {len(diffs)} |"
        )
    m, ci = mean_ci(every)
    print(f"| all | | | {m:+.2f} ± {ci:.2f} | {sum(d > 0 for d in every)} of {len(every)} |")


if __name__ == "__main__":
    main()
