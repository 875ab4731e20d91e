"""How much of one row's deficit against another comes from the pairs where it crashed.

    .venv/bin/python results/analyses/crash_pairs.py \\
        --run results/leaderboard/leaderboard.json:dagger_lookahead_velocity_s2 \\
        --reference results/leaderboard/leaderboard.json:informative_greedy

Both runs are ``LEADERBOARD_JSON:ROW`` and must hold the same (entry, seed) pairs. A pair is a
crash pair when the run's episode has at least one collision of ``--kinds`` (default: fixed
obstacles, the ground and the workspace's bounds, the collisions a planner that sees its
obstacles avoids; from the episode's ``collisions_by_kind``). Per entry and over the suite it
prints the pairs, the crash pairs, and run − reference (``--key``, default the headline:
% of the initial entropy removed within the budget) over all pairs, over the crash pairs and over
the others. The last line is what the crash pairs add to the suite's deficit: (crash pairs /
pairs) × (their mean − the others' mean), the part of the gap that would go if the crash pairs
lost no more than the others, and how many pairs the reference crashed in. A run that cannot be read, pairs that differ or an unknown kind
are refused with one line naming it (exit status 2).
"""

from __future__ import annotations

import argparse
import statistics

from seed_pairing import minus, pair_of, paired, read_row, read_run  # noqa: E402

from uav_info_env.cli import HelpFormatter  # noqa: E402

KINDS = ("fixed_obstacle", "moving_obstacle", "uav", "ground", "out_of_bounds", "diverged")
DEFAULT_KINDS = "fixed_obstacle,ground,out_of_bounds"


def crash_pairs(parser: argparse.ArgumentParser, text: str, kinds: list[str]) -> set[tuple[str, int]]:
    """The pairs of run ``text`` whose episode has a collision of one of ``kinds``."""
    crashed = set()
    for i, episode in enumerate(read_row(parser, text)):
        pair = pair_of(parser, text, i, episode)
        counts = episode.get("collisions_by_kind")
        if not isinstance(counts, dict):
            parser.error(f"{text!r}: episode {i} has no collisions_by_kind")
        try:
            if sum(float(counts.get(kind, 0)) for kind in kinds) > 0:
                crashed.add(pair)
        except (TypeError, ValueError):
            parser.error(f"{text!r}: episode {i}'s collisions_by_kind is not numeric")
    return crashed


def mean_or_none(values: list[float]) -> str:
    return f"{statistics.fmean(values):+.2f}" if values else "–"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--run", required=True, metavar="RUN", help="the row whose crashes are counted")
    parser.add_argument("--reference", required=True, metavar="RUN", help="the row it is measured against")
    parser.add_argument("--kinds", default=DEFAULT_KINDS, help=f"collision kinds, comma-separated, of {KINDS}")
    parser.add_argument("--key", default="budget_removed_pct", help="episode metric")
    return parser


def main(argv: list[str] | None = None) -> None:
    parser = build_parser()
    args = parser.parse_args(argv)
    kinds = [k.strip() for k in args.kinds.split(",") if k.strip()]
    unknown = [k for k in kinds if k not in KINDS]
    if not kinds or unknown:
        parser.error(f"--kinds: {unknown or args.kinds!r} not among {KINDS}")
    run, reference = read_run(parser, args.run, args.key), read_run(parser, args.reference, args.key)
    if set(run) != set(reference):
        parser.error(f"{args.reference!r}: its pairs differ from {args.run!r}'s; both must play the same pairs")
    crashed = crash_pairs(parser, args.run, kinds)
    keys = sorted(run)
    gap = dict(zip(keys, minus([run[k] for k in keys], [reference[k] for k in keys]), strict=True))
    print(f"run − reference ({args.key}); crash pairs: the run's episode has a collision of {', '.join(kinds)}\n")
    print("| entry | pairs | crash pairs | all pairs | crash pairs | other pairs |\n|---|---:|---:|---:|---:|---:|")
    for entry in [*sorted({e for e, _ in keys}), None]:
        chosen = [k for k in keys if entry is None or k[0] == entry]
        hit = [gap[k] for k in chosen if k in crashed]
        clean = [gap[k] for k in chosen if k not in crashed]
        label = "**suite**" if entry is None else entry
        print(
            f"| {label} | {len(chosen)} | {len(hit)} | {paired([gap[k] for k in chosen])} | "
            f"{mean_or_none(hit)} | {mean_or_none(clean)} |"
        )
    hit = [gap[k] for k in keys if k in crashed]
    clean = [gap[k] for k in keys if k not in crashed]
    excess = len(hit) / len(keys) * (statistics.fmean(hit) - statistics.fmean(clean)) if hit and clean else 0.0
    print(
        f"\nthe crash pairs add {excess:+.2f} points to the suite's {statistics.fmean(gap.values()):+.2f} "
        f"({len(hit)} of {len(keys)} pairs; the reference crashed in "
        f"{len(crash_pairs(parser, args.reference, kinds))})"
    )


if __name__ == "__main__":
    main()
