"""The communication sweep of suite v2: every policy on two layouts at six communication levels.

    .venv/bin/python -m baselines.comm_sweep                       # the reference policies, all seeds
    .venv/bin/python -m baselines.comm_sweep --policy results/checkpoints/dagger_entity_r2_s0.zip
    .venv/bin/python -m baselines.comm_sweep --seeds-per-entry 1 --max-steps 100   # smoke test
    .venv/bin/python -m baselines.comm_sweep --combine a/communication.json b/communication.json

The suite's ``[communication_sweep]`` table names the layouts (entries of the suite: their maps,
seeds, step limits and distance budgets) and the levels (a ``[communication]`` section each, from
the paper's central station to no links at all). Each (layout, level) is played like a leaderboard
entry (``uav_info_env.benchmark``'s episodes and metrics), and per policy, layout and level the script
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
from pathlib import Path

import numpy as np

from baselines.script_options import Int, PathValue
from uav_info_env import ScenarioError, UavInfoError
from uav_info_env.benchmark import DEFAULT_POLICIES, load_suite, open_policies
from uav_info_env.benchmark.board import json_safe
from uav_info_env.benchmark.play import play, progress_bar
from uav_info_env.benchmark.report import cell
from uav_info_env.benchmark.stats import mean_ci
from uav_info_env.cli import HelpFormatter
from uav_info_env.suite import layout_seed, scenario_of

ROOT = Path(__file__).resolve().parents[1]

METRICS = [
    ("bits_per_100m_budget", "bits / 100 m (budget)"),
    ("budget_removed_pct", "removed within budget (%)"),
    ("redundant_measurements", "redundant readings"),
    ("repeat_readings", "same-sensor repeats"),
    ("disagreement_bits", "disagreement (bits)"),
    ("messages", "messages"),
]
HEADLINE = "bits_per_100m_budget"


def sweep_entries(suite: dict) -> list[dict]:
    """One leaderboard entry per (layout, level): the layout's entry with the level's
    ``communication`` section, named ``"<layout> @ <level>"``."""
    sweep = suite["communication_sweep"]
    base = {entry["name"]: entry for entry in suite["entries"]}
    entries = []
    for layout in sweep["layouts"]:
        if layout not in base:
            raise ScenarioError(f"communication_sweep.layouts: no entry named {layout!r}")
        for level in sweep["levels"]:
            entry = dict(base[layout], name=f"{layout} @ {level['name']}", communication=dict(level["communication"]))
            entry.update(layout_entry=layout, level=level["name"])
            entries.append(entry)
    return entries


def check_levels(suite: dict) -> None:
    """Each level's ``communication`` section valid on each layout's map (the engine's own check;
    the suite's loader checks the sweep table's form), before anything is played. Raises
    ``ValueError`` naming the level and the layout."""
    levels = [level["name"] for level in suite["communication_sweep"]["levels"]]
    for entry in sweep_entries(suite):
        try:
            scenario_of(entry, layout_seed(entry, entry["seeds"][0]))
        except (UavInfoError, ValueError, TypeError, OSError) as error:
            j = levels.index(entry["level"])
            raise ValueError(
                f"communication_sweep.levels[{j}] ({entry['level']!r}) on {entry['layout_entry']!r}: {error}"
            ) from None


def summarise(suite: dict, results: dict[str, list[dict]]) -> dict:
    """``{policy: {layout: {level: {metric: (mean, ci)} + paired_vs_central}}}``."""
    sweep = suite["communication_sweep"]
    levels = [level["name"] for level in sweep["levels"]]
    summary: dict = {}
    for policy, episodes in results.items():
        for layout in sweep["layouts"]:
            rows = {}
            of_level = {
                lvl: sorted((e for e in episodes if e["entry"] == f"{layout} @ {lvl}"), key=lambda e: e["seed"])
                for lvl in levels
            }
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
    from baselines import apf

    shares = {}
    for setting in ("apf_paper", "apf_plus"):
        planner = {f"planner__{k}": v for k, v in apf.APF_SETTINGS[setting].items()}
        for level in levels:
            figures = apf.paper_aims(
                range(seeds), {**planner, "communication": dict(level["communication"])}, (apf.ANYWHERE,)
            )[apf.ANYWHERE]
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
        '"vs central" is the paired difference of bits / 100 m to the same policy with the central',
        "station (same seeds, same maps). Generated by `baselines/comm_sweep.py`.",
        "",
    ]
    for layout in sweep["layouts"]:
        lines += [
            f"## {layout}",
            "",
            "| policy | level | seeds | " + " | ".join(label for _, label in METRICS) + " | vs central |",
            "|---|---|---:|" + "---:|" * (len(METRICS) + 1),
        ]
        for policy, layouts in summary.items():
            for level in levels:
                row = layouts.get(layout, {}).get(level)
                if row is None:
                    continue
                cells = [cell(row[key]) for key, _ in METRICS] + [cell(row["vs_central"])]
                lines.append(f"| {policy} | {level} | {row['seeds']} | " + " | ".join(cells) + " |")
        lines.append("")
    if vb:
        lines += [
            "## Sec. V-B under each level",
            "",
            "The precise UAV's readings that follow a wide reading of the same target, precise UAV started anywhere.",
            "",
            "| level | " + " | ".join(vb) + " |",
            "|---|" + "---:|" * len(vb),
        ]
        for level in levels:
            cells = [
                f"{vb[s][level]['followed']}/{vb[s][level]['precise_measurements']} = {100 * vb[s][level]['share']:.0f} %"
                for s in vb
            ]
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
    parser.add_argument(
        "--suite", default="v2", help="a shipped suite's name or a suite TOML file with a [communication_sweep] table"
    )
    parser.add_argument("--policies", default=",".join(DEFAULT_POLICIES), help="comma-separated reference policies")
    parser.add_argument(
        "--ppo", type=PathValue(), action="append", default=[], help="learned checkpoint (.zip); repeatable"
    )
    parser.add_argument(
        "--seeds-per-entry", type=Int(1), default=None, help="the first K seeds of each layout (None: all)"
    )
    parser.add_argument("--max-steps", type=Int(1, 2**64 - 1), default=None, help="cap every step limit (smoke tests)")
    parser.add_argument(
        "--vb", type=Int(0), default=0, metavar="SEEDS", help="also measure Sec. V-B at every level over SEEDS episodes"
    )
    parser.add_argument("--out", type=PathValue(), default=ROOT / "out" / "communication", help="output folder")
    parser.add_argument(
        "--combine",
        type=PathValue(),
        nargs="+",
        help="communication.json files of runs with other policies: merge instead of playing",
    )
    args = parser.parse_args(argv)

    # Every value checked before anything is played: one line and exit status 2 for a bad one.
    try:
        suite = load_suite(args.suite)
    except UavInfoError as error:  # SuiteError: names the file, the entry and the field
        parser.error(f"--suite: {error}")
    if "communication_sweep" not in suite:
        parser.error(f"--suite: {args.suite} has no [communication_sweep] table")
    try:
        check_levels(suite)
    except ValueError as error:
        parser.error(f"--suite: {args.suite}: {error}")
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
    if not args.combine:
        specs = [p for p in args.policies.split(",") if p] + [str(c) for c in args.ppo]
        try:
            policies = open_policies(specs)
        except UavInfoError as error:  # PolicyError: names the policy and why
            parser.error(f"--policies/--ppo: {error}")

    if args.combine:
        results: dict[str, list[dict]] = {}
        vb = None
        for report in reports:
            for policy, episodes in report["episodes"].items():
                results.setdefault(policy, []).extend(episodes)
            vb = report.get("vb") or vb
    else:
        entries = [dict(e, seeds=e["seeds"][: args.seeds_per_entry]) for e in sweep_entries(suite)]
        update, close = progress_bar(len(policies) * sum(len(e["seeds"]) for e in entries))
        try:
            played = play(policies, {"version": suite["version"], "entries": entries}, args.max_steps, progress=update)
        finally:
            close()
        results = {name: row.episodes for name, row in played.items()}
        vb = vb_share(suite["communication_sweep"]["levels"], args.vb) if args.vb else None
    summary = summarise(suite, results)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "COMMUNICATION.md").write_text(markdown(suite, summary, vb))
    report = {"suite": suite["version"], "summary": summary, "vb": vb, "episodes": results}
    (args.out / "communication.json").write_text(json.dumps(json_safe(report), indent=1))
    written = [args.out / "COMMUNICATION.md", args.out / "communication.json"]
    try:
        written.append(plot(suite, summary, args.out))
    except ImportError:
        print("(matplotlib is not installed: no figure; pip install uav_info_env[plot])")
    print("wrote", ", ".join(str(p) for p in written))


if __name__ == "__main__":
    main()
