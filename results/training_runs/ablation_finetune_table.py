"""The ablation table of the PPO fine-tune (docs/training_results.md): each ranked checkpoint's
suite-v2 headline paired by (entry, seed) with the imitation policy's and the informative
greedy's episodes on the committed board (mean ± 95 % Student-t CI over the pairs, pairs ahead
and behind), its collisions per episode beside the imitation's on the same pairs, and per entry
the paired difference to the imitation.

    .venv/bin/python results/training_runs/ablation_finetune_table.py results/training_runs/ablation_finetune/rank_k20_*.json.gz
"""

from __future__ import annotations

import gzip
import json
import statistics
import sys
from pathlib import Path

from scipy import stats

ROOT = Path(__file__).resolve().parents[2]
BOARD = ROOT / "results" / "leaderboard" / "leaderboard.json"
IMITATION = "ppo:dagger_velocity_entity_r4_s2"
GREEDY = "informative_greedy"


def read(path: str | Path) -> dict:
    """A board's JSON, gzip-compressed (``.json.gz``, as committed) or not."""
    path = Path(path)
    raw = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
    return json.loads(raw)


def by_pair(episodes: list[dict]) -> dict[tuple[str, int], dict]:
    return {(e["entry"], int(e["seed"])): e for e in episodes}


def paired(ours: dict, theirs: dict, field: str = "budget_removed_pct") -> tuple[float, float, int, int, int]:
    """Mean difference, 95 % CI half-width, pairs ahead, behind, count over the shared pairs."""
    keys = sorted(set(ours) & set(theirs))
    diffs = [ours[k][field] - theirs[k][field] for k in keys]
    n = len(diffs)
    mean = statistics.fmean(diffs)
    half = stats.t.ppf(0.975, n - 1) * statistics.stdev(diffs) / n**0.5 if n > 1 else float("nan")
    return mean, half, sum(d > 0 for d in diffs), sum(d < 0 for d in diffs), n


def main(paths: list[str]) -> None:
    board = read(BOARD)["episodes"]
    imitation, greedy = by_pair(board[IMITATION]), by_pair(board[GREEDY])
    print("| checkpoint | pairs | headline (%) | − imitation (pairs ahead/behind) | − informative greedy | "
          "collisions / episode (imitation) |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    per_entry: dict[str, dict[str, tuple[float, float]]] = {}
    for path in paths:
        data = read(path)["episodes"]
        (name,) = [k for k in data if k.startswith("ppo:")]
        ours = by_pair(data[name])
        d, h, ahead, behind, n = paired(ours, imitation)
        g, gh, _, _, _ = paired(ours, greedy)
        keys = sorted(set(ours) & set(imitation))
        headline = statistics.fmean(ours[k]["budget_removed_pct"] for k in keys)
        crash = statistics.fmean(ours[k]["collisions"] for k in keys)
        crash_ref = statistics.fmean(imitation[k]["collisions"] for k in keys)
        print(f"| {name} | {n} | {headline:.1f} | {d:+.2f} ± {h:.2f} ({ahead}/{behind}) | {g:+.2f} ± {gh:.2f} | "
              f"{crash:.2f} ({crash_ref:.2f}) |")  # fmt: skip
        for entry in sorted({k[0] for k in keys}):
            sub = {k: v for k, v in ours.items() if k[0] == entry}
            e, eh, _, _, _ = paired(sub, imitation)
            per_entry.setdefault(entry, {})[name] = (e, eh)
    # An arm's runs pooled: per (entry, seed) that all its runs played, the mean over its runs of
    # the run's difference to the reference (one reference episode per pair, so the pairs stay
    # independent).
    arms: dict[str, dict[tuple[str, int], list[dict]]] = {}
    for path in paths:
        data = read(path)["episodes"]
        (name,) = [k for k in data if k.startswith("ppo:")]
        arm = name.removeprefix("ppo:").rsplit("_s", 1)[0]
        for key, episode in by_pair(data[name]).items():
            arms.setdefault(arm, {}).setdefault(key, []).append(episode)
    print()
    print("| arm (runs averaged per pair) | runs | pairs | − imitation (pairs ahead/behind) | − informative greedy |")
    print("|---|---|---|---|---|")
    for arm, runs in arms.items():
        field = "budget_removed_pct"
        count = max(len(v) for v in runs.values())  # the pairs every run of the arm played
        mean_of = {
            k: {field: statistics.fmean(e[field] for e in v)}
            for k, v in runs.items()
            if k in imitation and len(v) == count
        }
        d, h, ahead, behind, n = paired(mean_of, imitation)
        g, gh, _, _, _ = paired(mean_of, greedy)
        print(f"| {arm} | {count} | {n} | {d:+.2f} ± {h:.2f} ({ahead}/{behind}) | {g:+.2f} ± {gh:.2f} |")
    # Each arm against the control arm, both averaged over their runs per pair.
    field = "budget_removed_pct"
    averaged = {
        arm: {k: {field: statistics.fmean(e[field] for e in v)} for k, v in runs.items()
              if len(v) == max(len(w) for w in runs.values())}
        for arm, runs in arms.items()
    }  # fmt: skip
    if "control" in averaged:
        print()
        print("| arm − control (runs averaged per pair) | pairs | difference (pairs ahead/behind) |")
        print("|---|---|---|")
        for arm, ours in averaged.items():
            if arm != "control":
                d, h, ahead, behind, n = paired(ours, averaged["control"])
                print(f"| {arm} − control | {n} | {d:+.2f} ± {h:.2f} ({ahead}/{behind}) |")
    names = [read(p)["episodes"] for p in paths]
    columns = [next(k for k in n if k.startswith("ppo:")) for n in names]
    print()
    print("| entry | " + " | ".join(columns) + " |")
    print("|---|" + "---|" * len(columns))
    for entry, row in per_entry.items():
        cells = [f"{row[c][0]:+.1f} ± {row[c][1]:.1f}" if c in row else "" for c in columns]
        print(f"| {entry} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
