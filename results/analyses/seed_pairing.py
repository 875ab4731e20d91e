"""Several seeds of one training run against several of another, paired by (entry, seed) of the
suite, each side's seeds averaged per pair.

    .venv/bin/python results/analyses/seed_pairing.py \\
        --a results/training_runs/dagger_lookahead/leaderboard_s0/leaderboard.json:dagger_lookahead_velocity_s0 \\
            results/training_runs/dagger_lookahead/leaderboard_s1/leaderboard.json:dagger_lookahead_velocity_s1 \\
            results/training_runs/dagger_lookahead/leaderboard_s2/leaderboard.json:dagger_lookahead_velocity_s2 \\
        --b results/training_runs/dagger_velocity_v2/leaderboard_r6_s0_s2/leaderboard.json:ppo:dagger_velocity_entity_v2_r6_s0 \\
            results/training_runs/dagger_velocity_v2/leaderboard_r6_s1/leaderboard.json:ppo:dagger_velocity_entity_v2_r6_s1 \\
            results/training_runs/dagger_velocity_v2/leaderboard_r6_s0_s2/leaderboard.json:ppo:dagger_velocity_entity_v2_r6_s2 \\
        --reference results/leaderboard/leaderboard.json:informative_greedy \\
        --teacher results/leaderboard/leaderboard.json:lookahead

Each run is ``LEADERBOARD_JSON:ROW`` (the row's name as in the file's ``episodes``; the first
colon splits, so a row may be ``ppo:NAME``). Prints each run's headline (% of the initial entropy
removed within the budget, over its pairs); the paired difference A − B, with each side's runs
averaged per pair (mean ± 95 % CI, Student t, and how many pairs A is ahead of, level with and
behind B); A − reference and B − reference the same way; with ``--teacher``, the teacher −
reference and the share of the teacher's gain over the reference that A and B recover (mean of
side − reference over mean of teacher − reference); then A − B and A − reference per entry. Every
run must hold the same (entry, seed) pairs. A run that cannot be read, a row that is not in its
file or pairs that differ are refused with one line naming the run (exit status 2).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from uav_info_env.benchmark.stats import mean_ci
from uav_info_env.cli import HelpFormatter  # noqa: E402

Pairs = dict[tuple[str, int], float]


def read_row(parser: argparse.ArgumentParser, text: str) -> list[dict]:
    """The episodes of run ``text`` (``LEADERBOARD_JSON:ROW``); ``parser.error`` when the file
    cannot be read, is not a leaderboard, or has no such row or no episodes in it."""
    path, colon, row = text.partition(":")
    if not colon or not path or not row:
        parser.error(f"{text!r}: expected LEADERBOARD_JSON:ROW")
    try:
        episodes = json.loads(Path(path).read_text())["episodes"]
        if not isinstance(episodes, dict):
            raise TypeError("'episodes' is not a table of rows")
    except OSError as error:
        parser.error(f"{text!r}: cannot read {path}: {error.strerror or error}")
    except (ValueError, KeyError, TypeError) as error:
        parser.error(f"{text!r}: {path} is not a leaderboard.json ({error})")
    if row not in episodes:
        parser.error(f"{text!r}: no row {row!r} in {path}; it holds {sorted(episodes)}")
    if not isinstance(episodes[row], list) or not episodes[row]:
        parser.error(f"{text!r}: the row has no episodes")
    return episodes[row]


def pair_of(parser: argparse.ArgumentParser, text: str, i: int, episode: object) -> tuple[str, int]:
    """Episode ``i``'s ``(entry, seed)``; ``parser.error`` if it has none."""
    try:
        return str(episode["entry"]), int(episode["seed"])  # type: ignore[index]
    except (KeyError, TypeError, ValueError):
        parser.error(f"{text!r}: episode {i} has no entry and seed")


def read_run(parser: argparse.ArgumentParser, text: str, key: str) -> Pairs:
    """``(entry, seed) -> value`` of run ``text`` (``LEADERBOARD_JSON:ROW``); ``parser.error`` on
    anything malformed."""
    pairs: Pairs = {}
    for i, episode in enumerate(read_row(parser, text)):
        pair = pair_of(parser, text, i, episode)
        try:
            value = float(episode[key])
        except (KeyError, TypeError, ValueError):
            parser.error(f"{text!r}: episode {i} has no numeric {key!r}")
        if not math.isfinite(value):
            parser.error(f"{text!r}: episode {i}'s {key!r} is {value}")
        pairs[pair] = value
    return pairs


def per_pair_mean(runs: list[Pairs], keys: list[tuple[str, int]]) -> list[float]:
    """Each pair's value averaged over ``runs``."""
    return [statistics.fmean(run[k] for run in runs) for k in keys]


def paired(differences: list[float]) -> str:
    """``mean ± CI (ahead / level / behind)`` of per-pair differences."""
    m, ci = mean_ci(differences)
    ahead = sum(d > 1e-9 for d in differences)
    behind = sum(d < -1e-9 for d in differences)
    return f"{m:+.2f} ± {ci:.2f} ({ahead} / {len(differences) - ahead - behind} / {behind})"


def minus(x: list[float], y: list[float]) -> list[float]:
    return [a - b for a, b in zip(x, y, strict=True)]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--a", nargs="+", required=True, metavar="RUN", help="side A's runs, LEADERBOARD_JSON:ROW")
    parser.add_argument("--b", nargs="+", required=True, metavar="RUN", help="side B's runs")
    parser.add_argument("--reference", required=True, metavar="RUN", help="the row both sides are measured against")
    parser.add_argument("--teacher", metavar="RUN", help="the teacher, for the share of its gain recovered")
    parser.add_argument("--key", default="budget_removed_pct", help="episode metric")
    return parser


def main(argv: list[str] | None = None) -> None:
    parser = build_parser()
    args = parser.parse_args(argv)
    named = [("A", t) for t in args.a] + [("B", t) for t in args.b] + [("reference", args.reference)]
    if args.teacher:
        named.append(("teacher", args.teacher))
    runs = [(side, text, read_run(parser, text, args.key)) for side, text in named]
    keys = sorted(runs[0][2])
    for _, text, pairs in runs[1:]:
        if set(pairs) != set(keys):
            missing, extra = len(set(keys) - set(pairs)), len(set(pairs) - set(keys))
            parser.error(
                f"{text!r}: its pairs differ from {runs[0][1]!r}'s ({missing} missing, {extra} more); "
                "every run must play the same (entry, seed) pairs"
            )
    side_runs = {side: [pairs for s, _, pairs in runs if s == side] for side in ("A", "B", "reference", "teacher")}
    for side, text, pairs in runs:
        print(f"{side:9s} {statistics.fmean(pairs.values()):6.2f}  {text}")
    a, b = per_pair_mean(side_runs["A"], keys), per_pair_mean(side_runs["B"], keys)
    ref = per_pair_mean(side_runs["reference"], keys)
    print(f"\n{len(keys)} pairs; differences as mean ± 95 % CI (ahead / level / behind)")
    print(f"A - B          {paired(minus(a, b))}")
    print(f"A - reference  {paired(minus(a, ref))}")
    print(f"B - reference  {paired(minus(b, ref))}")
    if args.teacher:
        gain = statistics.fmean(minus(per_pair_mean(side_runs["teacher"], keys), ref))
        print(f"teacher - reference  {paired(minus(per_pair_mean(side_runs['teacher'], keys), ref))}")
        for side, values in (("A", a), ("B", b)):
            share = statistics.fmean(minus(values, ref)) / gain if gain else math.nan
            print(f"share of the teacher's gain recovered by {side}: {share:.1f}")
    print("\n| entry | A - B | A - reference |\n|---|---:|---:|")
    for entry in sorted({e for e, _ in keys}):
        rows = [i for i, (e, _) in enumerate(keys) if e == entry]
        print(f"| {entry} | {paired([a[i] - b[i] for i in rows])} | {paired([a[i] - ref[i] for i in rows])} |")


if __name__ == "__main__":
    main()
