"""The look-ahead planner's compute axis: its score against the informative greedy's at settings
costing about 1x, 10x and 100x the greedy's CPU per decision, on a subset of suite v2.

Every setting of the config (``baselines/configs/lookahead_compute.toml``: the suite, the
entries, the first seeds of each, the settings' `LookaheadParams` fields) plays each entry's
seeds side by side as the benchmark does (``uav_info_env.benchmark.play.play_entry``: the same
episodes as the board's for the same policy and seed), with the process CPU time of the policy's
calls measured around each (``time.process_time``, every thread of the process). A decision is
one call for one world at one step, so the CPU per decision is that time over the calls; the CPU
per episode is that time over the episodes; both are given, as ratios to the greedy's in the
same run (the machine is shared: ratios, not seconds, are what carry over).

Written to ``--out``: ``episodes.csv`` (per setting, entry and seed: the headline, the policy's
CPU seconds, its calls, and the look-ahead's counts) and ``summary.csv`` (per setting: CPU per
decision and per episode and their ratios to the greedy's, the mean headline, the paired
difference to the greedy with its 95 % CI, and the pairs ahead, tied and behind), and the
summary printed as a Markdown table.

    python -m baselines.lookahead_compute --out results/lookahead_compute/main
    python -m baselines.lookahead_compute --config baselines/configs/lookahead_compute_extra.toml \
        --workers 2 --out results/lookahead_compute/extra
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from baselines.script_options import Int, read_config
from uav_info_env import UavInfoError
from uav_info_env.benchmark import stats
from uav_info_env.benchmark.metrics import HEADLINE
from uav_info_env.benchmark.play import play_entry
from uav_info_env.benchmark.specs import open_policy
from uav_info_env.suite import load_suite, select

BASE = "informative_greedy"
CONFIG = Path(__file__).parent / "configs" / "lookahead_compute.toml"
STAT_KEYS = ("decisions", "choices", "switches", "rollouts")


class _Timed:
    """An entry's actor whose calls are timed in process CPU seconds and counted per world."""

    def __init__(self, actor: Any) -> None:
        self.actor, self.cpu, self.calls = actor, 0.0, 0

    def reset(self, seeds: list[int]) -> None:
        self.actor.reset(seeds)

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        start = time.process_time()
        actions = self.actor.act(worlds, observations)
        self.cpu += time.process_time() - start
        self.calls += len(worlds)
        return actions

    def local_minima_per_uav(self, world: int) -> float:
        return self.actor.local_minima_per_uav(world)


def spec_of(name: str, params: dict[str, Any]) -> str:
    """The benchmark spec of a setting: ``lookahead[field=value,...]`` (``lookahead``: none)."""
    if not params:
        return "lookahead"
    fields = ",".join(f"{k}={str(v).lower() if isinstance(v, bool) else v}" for k, v in params.items())
    return f"lookahead[{fields}]"


def play_setting(name: str, spec: str, entry: dict[str, Any]) -> list[dict[str, Any]]:
    """``spec``'s episodes on ``entry``'s seeds, each with the policy's CPU seconds and calls
    (the entry's, shared out evenly over its seeds: they are played side by side) and, for the
    look-ahead, its counts."""
    policy = open_policy(spec, name)
    timed: list[_Timed] = []

    def budgeted(envs: list[Any], budget: float) -> _Timed:
        timed.append(_Timed(base_actor(envs, budget)))
        return timed[-1]

    base_actor = policy.actor
    played = play_entry(dataclasses.replace(policy, make_budgeted_actor=budgeted), entry, list(entry["seeds"]))
    (actor,) = timed
    rows = []
    for k, episode in enumerate(played):
        row = {"setting": name, "entry": entry["name"], "seed": episode["seed"], "headline": episode[HEADLINE]}
        row["cpu_s"] = actor.cpu / len(played)
        row["calls"] = actor.calls / len(played)
        counts = getattr(actor.actor.instances[k], "stats", None) if hasattr(actor.actor, "instances") else None
        row.update({key: (counts or {}).get(key, 0) for key in STAT_KEYS})
        rows.append(row)
    return rows


def summarise(rows: list[dict[str, Any]], names: list[str]) -> list[dict[str, Any]]:
    """Per setting: CPU per decision and per episode (and their ratios to the greedy's), the mean
    headline, the paired difference to the greedy (95 % CI) and the pairs ahead, tied, behind."""
    by = {name: [r for r in rows if r["setting"] == name] for name in names}
    base = {(r["entry"], r["seed"]): r for r in by[BASE]}

    def per_decision(rs: list[dict[str, Any]]) -> float:
        return sum(r["cpu_s"] for r in rs) / sum(r["calls"] for r in rs)

    def per_episode(rs: list[dict[str, Any]]) -> float:
        return sum(r["cpu_s"] for r in rs) / len(rs)

    out = []
    for name in names:
        rs = by[name]
        diffs = [r["headline"] - base[(r["entry"], r["seed"])]["headline"] for r in rs]
        mean, half = stats.mean_ci([r["headline"] for r in rs])
        dmean, dhalf = stats.mean_ci(diffs)
        out.append(
            {
                "setting": name,
                "pairs": len(rs),
                "cpu_ms_per_decision": 1e3 * per_decision(rs),
                "cpu_ratio_per_decision": per_decision(rs) / per_decision(by[BASE]),
                "cpu_s_per_episode": per_episode(rs),
                "cpu_ratio_per_episode": per_episode(rs) / per_episode(by[BASE]),
                "mean_headline": mean,
                "mean_headline_ci": half,
                "paired_difference": dmean,
                "paired_difference_ci": dhalf,
                "ahead": sum(d > 0 for d in diffs),
                "tied": sum(d == 0 for d in diffs),
                "behind": sum(d < 0 for d in diffs),
                "rollouts_per_episode": sum(r["rollouts"] for r in rs) / len(rs),
                "switches_per_episode": sum(r["switches"] for r in rs) / len(rs),
            }
        )
    return out


def markdown(summary: list[dict[str, Any]]) -> str:
    """The summary as a Markdown table."""

    def ci(value: float, half: float) -> str:
        return f"{value:+.2f} ± {half:.2f}" if math.isfinite(half) else f"{value:+.2f}"

    lines = [
        "| setting | CPU / decision (× greedy) | CPU / episode (× greedy) | headline | paired vs greedy | ahead / tied / behind |",
        "|---|---|---|---|---|---|",
    ]
    for s in summary:
        lines.append(
            f"| `{s['setting']}` | {s['cpu_ratio_per_decision']:.1f} | {s['cpu_ratio_per_episode']:.1f} | "
            f"{s['mean_headline']:.2f} | {ci(s['paired_difference'], s['paired_difference_ci'])} | "
            f"{s['ahead']} / {s['tied']} / {s['behind']} |"
        )
    return "\n".join(lines)


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


CONFIG_KEYS = {"suite", "entries", "seeds_per_entry", "settings"}


def read_settings(
    parser: argparse.ArgumentParser, path: Path, seeds_per_entry: int | None
) -> tuple[list[dict[str, Any]], dict[str, str]]:
    """The config's entries (with their first seeds) and settings (name -> benchmark spec), every
    field checked before any work: a bad file, key or value is ``parser.error`` naming it."""
    config = read_config(parser, path)
    if set(config) != CONFIG_KEYS:
        parser.error(f"{path}: expected the keys {sorted(CONFIG_KEYS)}, got {sorted(config)}")
    try:
        k = seeds_per_entry or Int(1, 20).check(config["seeds_per_entry"])
    except argparse.ArgumentTypeError as error:
        parser.error(f"{path}: seeds_per_entry: {error}")
    if not isinstance(config["suite"], str) or not isinstance(config["entries"], list):
        parser.error(f"{path}: suite must be a name or path and entries a list of entry names")
    try:
        suite = select(load_suite(config["suite"]), config["entries"])
    except UavInfoError as error:
        parser.error(f"{path}: {error}")
    table = config["settings"]
    if not isinstance(table, dict) or not all(isinstance(p, dict) for p in table.values()):
        parser.error(f"{path}: settings must be a table of LookaheadParams tables")
    settings = {BASE: BASE} | {name: spec_of(name, dict(p)) for name, p in table.items()}
    for name, spec in settings.items():
        try:
            open_policy(spec, name)  # the engine checks the parameters when the spec is read
        except UavInfoError as error:
            parser.error(f"{path}: settings.{name}: {error}")
    return [dict(e, seeds=list(e["seeds"])[:k]) for e in suite["entries"]], settings


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--config", type=Path, default=CONFIG, help="the settings, entries and seeds (TOML)")
    parser.add_argument("--out", type=Path, required=True, help="folder for episodes.csv and summary.csv")
    parser.add_argument(
        "--workers", type=Int(1, 64), default=1, help="processes, one (setting, entry) job each at a time"
    )
    parser.add_argument("--seeds-per-entry", type=Int(1, 20), default=None, help="override the config's first K seeds")
    args = parser.parse_args(argv)
    entries, settings = read_settings(parser, args.config, args.seeds_per_entry)
    jobs = [(name, spec, entry) for name, spec in settings.items() for entry in entries]
    args.out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    if args.workers > 1:
        with ProcessPoolExecutor(args.workers, mp_context=get_context("spawn")) as pool:
            for played in pool.map(play_setting, *zip(*jobs)):
                rows += played
                print(f"{played[0]['setting']} on {played[0]['entry']}: done", file=sys.stderr, flush=True)
    else:
        for job in jobs:
            rows += play_setting(*job)
            print(f"{job[0]} on {job[2]['name']}: done", file=sys.stderr, flush=True)
    write_csv(args.out / "episodes.csv", rows)
    summary = summarise(rows, list(settings))
    write_csv(args.out / "summary.csv", summary)
    print(markdown(summary))


if __name__ == "__main__":
    main()
