"""Whether a policy's UAVs look at targets that obstacles hide from them: each policy played on
suite entries, and at every decision, for every live UAV, what it sees of the targets it has
not measured yet.

    .venv/bin/python results/analyses/hidden_views.py \\
        --policy informative_greedy --policy results/checkpoints/dagger_lookahead_velocity_s2.zip \\
        --entries clutter_1,clutter_2,clutter_3,density_37,density_75 --out out/hidden_views

A UAV's decision is counted as

- ``clear`` when one of the targets it knows of and has not measured is in its FOV with a clear
  line of sight (it is reading it, or will once its dwell is complete),
- ``hidden`` when such a target is in its FOV but every one of them is hidden by an obstacle
  (it is where a reading would be, and cannot take it),
- ``elsewhere`` otherwise,

from ``World.target_views`` before the decision's action. Per entry and policy it prints the live
UAV-decisions, the share of each kind, and ``hidden / (hidden + clear)``: of the decisions spent
over a target it still needs, the share in which an obstacle hid it. The episodes are the
benchmark's own (the same seeds, budget and worlds as the board's rows), so each policy's
headline is printed beside them. Writes ``OUT/hidden_views.json``. A bad policy, entry or seed is
one line and exit status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from uav_info_env import UavInfoError
from uav_info_env.benchmark import open_policy
from uav_info_env.benchmark.play import play
from uav_info_env.cli import HelpFormatter
from uav_info_env.suite import DEFAULT_DISTANCE_BUDGET, load_suite, select

KINDS = ("clear", "hidden", "elsewhere")


def classify(needed: np.ndarray, in_fov: np.ndarray, line_of_sight: np.ndarray) -> str:
    """One UAV's decision from its views of the targets (bool arrays, one entry per target)."""
    looked_at = needed & in_fov
    if np.any(looked_at & line_of_sight):
        return "clear"
    if np.any(looked_at):
        return "hidden"
    return "elsewhere"


def count_views(world: Any, counts: Counter) -> None:
    """Adds the kinds of ``world``'s live UAVs' current decisions to ``counts``."""
    measured = world.measured_by()
    for j in np.flatnonzero(world.alive()):
        in_fov, line_of_sight = world.target_views(int(j))
        needed = world.own_target_known(int(j)) & ~measured[j]
        counts[classify(needed, in_fov, line_of_sight)] += 1


class Watched:
    """An `Actor` that counts its UAVs' views (per entry, into ``counts``) before each decision
    of the wrapped actor."""

    def __init__(self, actor: Any, envs: list[Any], counts: Counter) -> None:
        self.actor, self.envs, self.counts = actor, envs, counts

    def reset(self, seeds: list[int]) -> None:
        self.actor.reset(seeds)

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        for k in worlds:
            count_views(self.envs[k].world, self.counts)
        return self.actor.act(worlds, observations)

    def local_minima_per_uav(self, world: int) -> float:
        return self.actor.local_minima_per_uav(world)


def watched(policy: Any, counts: Counter) -> Any:
    """``policy`` with every actor it builds wrapped in `Watched`, counting into ``counts``."""
    budgeted = policy.make_budgeted_actor
    return dataclasses.replace(
        policy,
        make_actor=lambda envs: Watched(policy.make_actor(envs), envs, counts),
        make_budgeted_actor=None
        if budgeted is None
        else (lambda envs, budget: Watched(budgeted(envs, budget), envs, counts)),
        spec=None,
    )


def shares(counts: Counter) -> dict[str, Any]:
    total = sum(counts[k] for k in KINDS)
    over_target = counts["hidden"] + counts["clear"]
    return {
        "uav_decisions": total,
        **{k: counts[k] / total if total else 0.0 for k in KINDS},
        "hidden_of_over_target": counts["hidden"] / over_target if over_target else 0.0,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--policy", action="append", required=True, help="a policy as the benchmark opens it; repeat")
    parser.add_argument("--entries", default=None, help="comma-separated entries (default: all of suite v2)")
    parser.add_argument("--seeds", default=None, help="seeds of every entry, e.g. 0-3 (default: the suite's)")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    args = parser.parse_args(argv)
    try:
        suite = load_suite("v2")
        chosen = select(suite, args.entries, args.seeds)
        policies = [open_policy(text) for text in args.policy]
    except (UavInfoError, ValueError) as error:
        parser.error(str(error))
    names = [p.name for p in policies]
    if len(set(names)) != len(names):
        parser.error(f"--policy: two policies share a row name ({names})")
    result: dict[str, Any] = {p.name: {} for p in policies}
    totals = {p.name: Counter() for p in policies}
    for entry in chosen["entries"]:
        counts = {p.name: Counter() for p in policies}
        one_entry = dict(chosen, entries=[entry])
        played = play([watched(p, counts[p.name]) for p in policies], one_entry, None, DEFAULT_DISTANCE_BUDGET)
        for p in policies:
            episodes = played[p.name].episodes
            if not episodes:  # the policy cannot play this entry
                continue
            headline = statistics.fmean(e["budget_removed_pct"] for e in episodes)
            result[p.name][entry["name"]] = {
                **shares(counts[p.name]),
                "headline_pct": headline,
                "episodes": len(episodes),
            }
            totals[p.name] += counts[p.name]
    for p in policies:
        result[p.name]["all"] = shares(totals[p.name])
    print(
        f"{'policy':<34} {'entry':<14} {'decisions':>9} {'clear':>6} {'hidden':>6} {'hidden/over':>11} {'headline':>8}"
    )
    for name, rows in result.items():
        for entry, row in rows.items():
            headline = f"{row['headline_pct']:8.1f}" if "headline_pct" in row else " " * 8
            print(
                f"{name:<34} {entry:<14} {row['uav_decisions']:>9} {row['clear']:6.1%} {row['hidden']:6.1%} "
                f"{row['hidden_of_over_target']:11.1%} {headline}"
            )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "hidden_views.json").write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}/hidden_views.json", file=sys.stderr)


if __name__ == "__main__":
    main()
