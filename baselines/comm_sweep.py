"""The communication sweep of suite v2: every policy on two layouts at six communication levels.

    .venv/bin/python baselines/comm_sweep.py                       # the reference policies, all seeds
    .venv/bin/python baselines/comm_sweep.py --ppo docs/checkpoints/dagger_entity_r2_s0.zip
    .venv/bin/python baselines/comm_sweep.py --seeds-per-entry 1 --max-steps 100   # smoke test
    .venv/bin/python baselines/comm_sweep.py --combine a/communication.json b/communication.json

The suite's ``[communication_sweep]`` table names the layouts (entries of the suite: their maps,
seeds, step limits and distance budgets) and the levels (a ``[communication]`` section each, from
the paper's central station to no links at all). Each (layout, level) is played like a leaderboard
entry (``leaderboard.py``'s episodes and metrics), and per policy, layout and level the script
reports bits / 100 m within the distance budget, the % of the initial entropy removed within it,
redundant readings (of a target the team had resolved), same-sensor repeats (a reading of a target
by a sensor model the team already has a reading of, which Sec. V-A says cannot make it more
certain), the UAVs' final disagreement with the team (bits) and the messages sent, each
mean ± 95 % CI over the seeds, plus the paired difference to the same policy at ``central`` (same
seeds, same maps). With ``--vb`` it also measures Sec. V-B's implicit cooperation (the share of the
precise UAV's readings that follow a wide reading, ``apf.py``'s aim) at every level, for the precise
UAV started anywhere in the workspace.

Writes ``communication.json``, ``COMMUNICATION.md`` and ``communication.png`` (bits / 100 m against
the level, one panel per layout) into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import leaderboard as lb  # noqa: E402
from rl_stats import mean_ci  # noqa: E402

from uav_info_env.cli import HelpFormatter  # noqa: E402
from script_options import Int, PathValue  # noqa: E402

METRICS = [
    ("bits_per_100m_budget", "bits / 100 m (budget)"),
    ("budget_removed_pct", "removed within budget (%)"),
    ("redundant_measurements", "redundant readings"),
    ("repeat_readings", "same-sensor repeats"),
    ("disagreement_bits", "disagreement (bits)"),
    ("messages", "messages"),
]
HEADLINE = "bits_per_100m_budget"


REFERENCE_POLICIES = ("random", "greedy", "informative_greedy", "privileged_routing")


def check_sweep(suite: dict) -> None:
    """The suite's ``[communication_sweep]`` table in form and meaning, before anything is
    played: ``layouts`` name entries of the suite (with seeds), ``levels`` are tables of a
    ``name`` and a ``communication`` section, and each level's section is valid on each layout's
    map (the engine's own check). Raises ``ValueError`` naming the key at fault."""
    sweep = suite.get("communication_sweep")
    if not isinstance(sweep, dict):
        raise ValueError("communication_sweep: expected a table with layouts and levels")
    unknown = sorted(set(sweep) - {"layouts", "levels"})
    if unknown:
        raise ValueError(f"communication_sweep: unknown key(s) {unknown}; keys: ['layouts', 'levels']")
    layouts, levels = sweep.get("layouts"), sweep.get("levels")
    if not isinstance(layouts, list) or not layouts or not all(isinstance(name, str) for name in layouts):
        raise ValueError(f"communication_sweep.layouts: expected a non-empty list of entry names, got {layouts!r:.80}")
    if not isinstance(levels, list) or not levels:
        raise ValueError(f"communication_sweep.levels: expected a non-empty list of tables, got {levels!r:.80}")
    entries = {entry.get("name"): entry for entry in suite.get("entries", []) if isinstance(entry, dict)}
    for i, layout in enumerate(layouts):
        if layout not in entries:
            raise ValueError(f"communication_sweep.layouts[{i}]: no entry named {layout!r}; entries: {sorted(map(str, entries))}")
        seeds = entries[layout].get("seeds")
        if not isinstance(seeds, list) or not seeds or not all(type(s) is int and 0 <= s < 2**64 for s in seeds):
            raise ValueError(f"{layout}.seeds: expected a non-empty list of integers in [0, 2^64), got {seeds!r:.80}")
    names = set()
    for j, level in enumerate(levels):
        where = f"communication_sweep.levels[{j}]"
        if not isinstance(level, dict) or set(level) != {"name", "communication"}:
            raise ValueError(f"{where}: expected a table of exactly 'name' and 'communication', got {level!r:.80}")
        if not isinstance(level["name"], str) or not level["name"] or level["name"] in names:
            raise ValueError(f"{where}.name: expected a name no other level has, got {level['name']!r:.80}")
        names.add(level["name"])
        if not isinstance(level["communication"], dict):
            raise ValueError(f"{where}.communication: expected a table, got {level['communication']!r:.80}")
    for entry in sweep_entries(suite):
        try:
            lb.scenario_of(entry, lb.layout_seed(entry, entry["seeds"][0]))
        except (lb.uie.UavInfoError, ValueError, TypeError, OSError) as error:
            j = [level["name"] for level in levels].index(entry["level"])
            raise ValueError(f"communication_sweep.levels[{j}] ({entry['level']!r}) on {entry['layout_entry']!r}: {error}") from None


def check_policies(names: list[str]) -> None:
    """Every name a reference policy of the leaderboard (or an old alias of one)."""
    for name in names:
        try:
            apf = lb.apf_planner(name)
        except ValueError as error:  # an APF setting with an unknown extension
            raise ValueError(f"--policies: {error}") from None
        if name not in REFERENCE_POLICIES and apf is None:
            raise ValueError(f"--policies: unknown policy {name!r}; policies: {[*REFERENCE_POLICIES, 'apf_paper', 'apf_plus']}")


def sweep_entries(suite: dict) -> list[dict]:
    """One leaderboard entry per (layout, level): the layout's entry with the level's
    ``communication`` section, named ``"<layout> @ <level>"``."""
    sweep = suite["communication_sweep"]
    base = {entry["name"]: entry for entry in suite["entries"]}
    entries = []
    for layout in sweep["layouts"]:
        if layout not in base:
            raise lb.uie.ScenarioError(f"communication_sweep.layouts: no entry named {layout!r}")
        for level in sweep["levels"]:
            entry = dict(base[layout], name=f"{layout} @ {level['name']}", communication=dict(level["communication"]))
            entry.update(layout_entry=layout, level=level["name"])
            entries.append(entry)
    return entries


def summarise(suite: dict, results: dict[str, list[dict]]) -> dict:
    """``{policy: {layout: {level: {metric: (mean, ci)} + paired_vs_central}}}``."""
    sweep = suite["communication_sweep"]
    levels = [level["name"] for level in sweep["levels"]]
    summary: dict = {}
    for policy, episodes in results.items():
        for layout in sweep["layouts"]:
            rows = {}
            of_level = {lvl: sorted((e for e in episodes if e["entry"] == f"{layout} @ {lvl}"), key=lambda e: e["seed"]) for lvl in levels}
            central = {e["seed"]: e[HEADLINE] for e in of_level[levels[0]]}
            for level in levels:
                played = of_level[level]
                if not played:
                    continue
                row = {key: mean_ci([float(e[key]) for e in played]) for key, _ in METRICS}
                pairs = [e[HEADLINE] - central[e["seed"]] for e in played if e["seed"] in central]
                row["vs_central"] = mean_ci(pairs) if pairs else (math.nan, math.nan)
                row["seeds"] = len(played)
                rows[level] = row
            summary.setdefault(policy, {})[layout] = rows
    return summary


def vb_share(levels: list[dict], seeds: int) -> dict:
    """Sec. V-B per level and APF setting: the precise UAV's readings that follow a wide reading,
    over ``seeds`` episodes with the precise UAV started anywhere (``apf.py``'s aim)."""
    import apf

    shares = {}
    for setting in ("apf_paper", "apf_plus"):
        planner = {f"planner__{k}": v for k, v in apf.APF_SETTINGS[setting].items()}
        for level in levels:
            figures = apf.paper_aims(range(seeds), {**planner, "communication": dict(level["communication"])}, (apf.ANYWHERE,))[apf.ANYWHERE]
            shares.setdefault(setting, {})[level["name"]] = {
                "followed": figures["followed"],
                "precise_measurements": figures["precise_measurements"],
                "share": figures["share"],
            }
    return shares


def markdown(suite: dict, summary: dict, vb: dict | None) -> str:
    sweep = suite["communication_sweep"]
    levels = [level["name"] for level in sweep["levels"]]
    lines = [
        f"# Communication sweep (suite {suite['version']})",
        "",
        "Each policy on each layout at each communication level; mean ± 95 % CI over the seeds.",
        "\"vs central\" is the paired difference of bits / 100 m to the same policy with the central",
        "station (same seeds, same maps). Generated by `baselines/comm_sweep.py`.",
        "",
    ]
    for layout in sweep["layouts"]:
        lines += [f"## {layout}", "", "| policy | level | seeds | " + " | ".join(label for _, label in METRICS) + " | vs central |", "|---|---|---:|" + "---:|" * (len(METRICS) + 1)]
        for policy, layouts in summary.items():
            for level in levels:
                row = layouts.get(layout, {}).get(level)
                if row is None:
                    continue
                cells = [lb.cell(row[key]) for key, _ in METRICS] + [lb.cell(row["vs_central"])]
                lines.append(f"| {policy} | {level} | {row['seeds']} | " + " | ".join(cells) + " |")
        lines.append("")
    if vb:
        lines += ["## Sec. V-B under each level", "", "The precise UAV's readings that follow a wide reading of the same target, precise UAV started anywhere.", "", "| level | " + " | ".join(vb) + " |", "|---|" + "---:|" * len(vb)]
        for level in levels:
            cells = [f"{vb[s][level]['followed']}/{vb[s][level]['precise_measurements']} = {100 * vb[s][level]['share']:.0f} %" for s in vb]
            lines.append(f"| {level} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def plot(suite: dict, summary: dict, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweep = suite["communication_sweep"]
    levels = [level["name"] for level in sweep["levels"]]
    fig, axes = plt.subplots(1, len(sweep["layouts"]), figsize=(6.5 * len(sweep["layouts"]), 4.5), sharey=False)
    for ax, layout in zip(np.atleast_1d(axes), sweep["layouts"]):
        for policy, layouts in summary.items():
            rows = layouts.get(layout, {})
            xs = [i for i, lvl in enumerate(levels) if lvl in rows]
            means = [rows[levels[i]][HEADLINE][0] for i in xs]
            cis = [rows[levels[i]][HEADLINE][1] for i in xs]
            ax.errorbar(xs, means, yerr=cis, marker="o", capsize=3, label=policy)
        ax.set_xticks(range(len(levels)))
        ax.set_xticklabels(levels, rotation=30, ha="right")
        ax.set_title(layout)
        ax.set_ylabel("bits / 100 m within the budget")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.tight_layout()
    path = out / "communication.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--suite", type=PathValue(), default=lb.DEFAULT_SUITE, help="the suite (TOML) with a [communication_sweep] table")
    parser.add_argument("--policies", default="random,greedy,informative_greedy,apf_paper,apf_plus,privileged_routing", help="comma-separated reference policies")
    parser.add_argument("--ppo", type=PathValue(), action="append", default=[], help="learned checkpoint (.zip); repeatable")
    parser.add_argument("--seeds-per-entry", type=Int(1), default=None, help="the first K seeds of each layout (None: all)")
    parser.add_argument("--max-steps", type=Int(1, 2**64 - 1), default=None, help="cap every step limit (smoke tests)")
    parser.add_argument("--vb", type=Int(0), default=0, metavar="SEEDS", help="also measure Sec. V-B at every level over SEEDS episodes")
    parser.add_argument("--out", type=PathValue(), default=lb.ROOT / "out" / "communication", help="output folder")
    parser.add_argument("--combine", type=PathValue(), nargs="+", help="communication.json files of runs with other policies: merge instead of playing")
    args = parser.parse_args(argv)

    # Every value checked before anything is played: one line and exit status 2 for a bad one.
    try:
        suite = lb.load_suite(args.suite)
    except OSError as error:
        parser.error(f"--suite: cannot read {args.suite}: {error.strerror or error}")
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, lb.uie.UavInfoError, ValueError) as error:
        parser.error(f"--suite: {args.suite}: {error}")
    if "communication_sweep" not in suite:
        parser.error(f"--suite: {args.suite} has no [communication_sweep] table")
    try:
        check_sweep(suite)
    except ValueError as error:
        parser.error(f"--suite: {args.suite}: {error}")
    names = [lb.POLICY_ALIASES.get(p, p) for p in args.policies.split(",") if p]
    try:
        check_policies(names)
    except ValueError as error:
        parser.error(str(error))
    for checkpoint in args.ppo:
        if not checkpoint.is_file():
            parser.error(f"--ppo: no checkpoint at {checkpoint}")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out: {args.out} is not a folder")
    reports = []
    for path in args.combine or []:
        try:
            report = json.loads(path.read_text())
        except OSError as error:
            parser.error(f"--combine: cannot read {path}: {error.strerror or error}")
        except (ValueError, UnicodeDecodeError) as error:
            parser.error(f"--combine: {path}: not JSON: {error}")
        if not isinstance(report, dict) or not isinstance(report.get("episodes"), dict):
            parser.error(f"--combine: {path}: not a communication.json (no 'episodes' table)")
        reports.append(report)

    if args.combine:
        results: dict[str, list[dict]] = {}
        vb = None
        for report in reports:
            for policy, episodes in report["episodes"].items():
                results.setdefault(policy, []).extend(episodes)
            vb = report.get("vb") or vb
    else:
        policies = [(name, None) for name in names]
        policies += [(f"ppo:{Path(c).stem}", c) for c in args.ppo]
        results, _ = lb.evaluate({"entries": sweep_entries(suite)}, policies, args.seeds_per_entry, args.max_steps)
        vb = vb_share(suite["communication_sweep"]["levels"], args.vb) if args.vb else None
    summary = summarise(suite, results)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "COMMUNICATION.md").write_text(markdown(suite, summary, vb))
    report = {"suite": suite["version"], "summary": summary, "vb": vb, "episodes": results}
    (args.out / "communication.json").write_text(json.dumps(lb.json_safe(report), indent=1))
    written = [args.out / "COMMUNICATION.md", args.out / "communication.json"]
    try:
        written.append(plot(suite, summary, args.out))
    except ImportError:
        print("(matplotlib is not installed: no figure; pip install uav_info_env[plot])")
    print("wrote", ", ".join(str(p) for p in written))


if __name__ == "__main__":
    main()
