"""What a board is written as: the Markdown page, CSV tables, a LaTeX table and marl-eval's JSON.

The page's header says what was played (entries, seeds, episodes); an entry a row did not play is
"not played", one it cannot play "incompatible"; an interval that needs two runs per entry is
"n/a" below that, and a table with nothing in it is left out.
"""

from __future__ import annotations

import csv
import io
import math
from typing import Any

from . import stats
from .board import BoardData
from .metrics import COLLISION_KINDS, ENTRY_METRICS, HEADLINE, METRICS
from .policy import NOT_FAIR, apf_planner

__all__ = ["csv_episodes", "csv_summary", "latex_table", "markdown", "marl_eval"]

# The episode metrics in the CSV and in marl-eval's JSON (besides entry, seed and the row).
# The leaderboard row of the bound on the expected headline (`uav_info_env.benchmark.bound_mean`).
MEAN_BOUND_LABEL = "bound on the mean"
EXPORTED = [k for k, _ in METRICS] + ["local_minima_per_uav"]


def cell(values: tuple[float, float]) -> str:
    """``mean ± half`` (a t-interval), "–" when undefined, "n/a" for the half-width of one value."""
    mean, half = values
    if math.isnan(mean):
        return "–"
    return f"{mean:.3g} ± " + ("n/a" if math.isnan(half) else f"{half:.2g}")


def interval_cell(values: tuple[float, float, float] | None) -> str:
    """``point [lower, upper]`` (a bootstrap interval); ``point [n/a]`` when the interval is
    undefined (fewer than two runs per entry), "–" without a point."""
    if values is None or math.isnan(values[0]):
        return "–"
    if math.isnan(values[1]):
        return f"{values[0]:.3g} [n/a]"
    return f"{values[0]:.3g} [{values[1]:.3g}, {values[2]:.3g}]"


def label(name: str) -> str:
    return NOT_FAIR.get(name, name)


def markdown(board: BoardData, written_by: str = "`python -m uav_info_env.benchmark`") -> str:
    """The board's page."""
    suite = board.suite
    entries = [e["name"] for e in suite["entries"]]
    played = board.played_entries()
    held_out = {e["name"]: e.get("held_out", False) for e in suite["entries"]}
    episodes = sum(len(row.episodes) for row in board.rows.values())
    seeds = sorted({(e["entry"], e["seed"]) for row in board.rows.values() for e in row.episodes})
    statistics = {name: row.statistics() for name, row in board.rows.items()}
    cap = (
        f" Step limits capped at {board.max_steps_cap} (a smoke test, not the suite's numbers)."
        if board.max_steps_cap
        else ""
    )
    lines = [
        f"# Leaderboard (suite {suite['version']})",
        "",
        f"{len(board.rows)} {'policy' if len(board.rows) == 1 else 'policies'}, {episodes} episodes on {len(played)} of the suite's {len(entries)} entries "
        f"({len(seeds)} (entry, seed) pairs). Written by {written_by}.{cap}",
        "",
        "Mean ± 95 % CI (Student t) over each policy's episodes. For the headline, also the interquartile mean "
        "(IQM, the mean of the middle 50 % of episodes) with its 95 % stratified bootstrap CI (seeds resampled "
        f'within each entry; rliable; {stats.REPS} replications, seed {stats.SEED}; "n/a" with fewer than '
        f"{stats.MIN_RUNS} seeds in an entry). Headline: the entropy removed by the time the team has flown the "
        "entry's distance budget per UAV, as % of the episode's initial entropy (comparable across entries; a "
        "team that flies less keeps what it removed, so crashing or stopping earns nothing more). Removed by T: "
        "% of initial entropy removed by the entry's time budget; area: the mean over the step limit of the % "
        "removed so far (so hovering costs); time and distance to 50 % of the initial entropy are over the "
        "episodes that reach it. Log-loss: mean over targets of −log2 of the belief's probability of the true "
        'class. CIs are "n/a" over a single episode. privileged_routing knows every target and obstacle from '
        "the start: not a fair competitor and not an upper bound. lookahead_privileged's rollouts run on copies of "
        "the real world (the true hidden classes): an upper reference, not a fair competitor. Entries marked held-out lie outside the "
        "training distribution (team size, target count or obstacle density).",
    ]
    plots = [
        "`entries.png` (per-entry headline with 95 % CIs)",
        "`entropy_vs_distance.png` (entropy removed vs distance flown per UAV, per policy)",
    ]
    if _density_levels(board):
        plots.append("`density.png` (the density sweep)")
    if episodes:
        lines += ["", "Plots beside this file: " + ", ".join(plots) + "."]
    lines += [
        "",
        "| policy | episodes | removed within budget (% of initial), IQM [95 % CI] | "
        + " | ".join(text for _, text in METRICS)
        + " |",
        "|---" * (len(METRICS) + 3) + "|",
    ]
    for name, row in board.rows.items():
        entries_played = len({e["entry"] for e in row.episodes})
        count = f"{len(row.episodes)} ({entries_played}/{len(entries)} entries)"
        s = statistics[name]
        lines.append(
            f"| {label(name)} | {count} | {interval_cell(s['iqm_headline'])} | "
            + " | ".join(cell(s["summary"][k]) for k, _ in METRICS)
            + " |"
        )
    bounds = board.bounds()
    if bounds:
        headline = [b[HEADLINE] for b in bounds]
        lines.append(
            f"| **upper bound** (by proof, not a policy) | {len(bounds)} | {interval_cell(board.bound_iqm())} | "
            + " | ".join(cell(stats.mean_ci(headline)) if k == HEADLINE else "–" for k, _ in METRICS)
            + " |"
        )
        mean_bound = [b["mean_bound_pct"] for b in bounds]
        lines.append(
            f"| **{MEAN_BOUND_LABEL}** (by proof, not a policy; for 3+ readers in reach, a Monte Carlo rise term) "
            f"| {len(bounds)} | – | "
            + " | ".join(cell(stats.mean_ci(mean_bound)) if k == HEADLINE else "–" for k, _ in METRICS)
            + " |"
        )
    if played:
        lines += _entry_lines(board, played, held_out, bounds)
    pairs = board.pairs()
    if pairs:
        lines += [
            "",
            "Every pair of policies, paired by (entry, seed): the first's headline (% of initial entropy removed "
            "within the budget) minus the second's (mean ± 95 % CI over the pairs), the pairs in which the first "
            "is ahead, tied and behind, and the probability of improvement P(first > second): the chance that the "
            "first's episode beats the second's on the same entry, averaged over entries, with its 95 % stratified "
            "bootstrap CI (rliable):",
            "",
            "| pair | difference (percentage points) | ahead | tied | behind | P(first > second) [95 % CI] |",
            "|---|---|---|---|---|---|",
        ]
        for pair, p in pairs.items():
            lines.append(
                f"| {pair} | {cell(p['difference'])} | {p['ahead']} | {p['tied']} | {p['behind']} "
                f"| {interval_cell(p['probability_of_improvement'])} |"
            )
    lines += _bound_lines(board, bounds)
    lines += _gap_closed_lines(board)
    if episodes:
        lines += _collision_lines(board, statistics)
    lines += _ablation_lines(board)
    lines += _density_lines(board)
    lines += _notes(board)
    return "\n".join(lines) + "\n"


def _entry_lines(
    board: BoardData, played: list[str], held_out: dict[str, bool], bounds: list[dict[str, Any]]
) -> list[str]:
    names = list(board.rows)
    lines = [
        "",
        "Per entry ("
        + ", ".join(text for _, text in ENTRY_METRICS)
        + ("; last columns: the upper bound and the bound on the mean, on the first" if bounds else "")
        + "):",
        "",
        "| entry | " + " | ".join(names) + (" | upper bound | bound on the mean |" if bounds else " |"),
        "|---" * (len(names) + 1 + 2 * bool(bounds)) + "|",
    ]
    for entry in played:
        cells = []
        for name in names:
            row = board.rows[name]
            episodes = [e for e in row.episodes if e["entry"] == entry]
            if episodes:
                cells.append(" / ".join(cell(stats.mean_ci([e[k] for e in episodes])) for k, _ in ENTRY_METRICS))
            else:
                cells.append("incompatible" if entry in row.incompatible else "not played")
        if bounds:
            cells.append(cell(stats.mean_ci([b[HEADLINE] for b in bounds if b["entry"] == entry])))
            cells.append(cell(stats.mean_ci([b["mean_bound_pct"] for b in bounds if b["entry"] == entry])))
        shown = f"{entry} (held-out)" if held_out.get(entry) else entry
        lines.append(f"| {shown} | " + " | ".join(cells) + " |")
    return lines


def _bound_lines(board: BoardData, bounds: list[dict[str, Any]]) -> list[str]:
    if not bounds:
        return []
    by_pair = {(b["entry"], b["seed"]): b[HEADLINE] for b in bounds}
    above = board.above_the_bound()
    lines = [
        "",
        "Upper bound (by proof; the benchmark docs give the argument): per (entry, seed), a number no policy's "
        "headline can exceed, computed from the start positions, the targets, their priors and true classes, the "
        "sensors and their fields of view. Per policy, the mean gap (bound minus headline, percentage points, "
        "over the pairs it played) and the pairs in which it exceeds the bound (0 by proof):",
        "",
        "| policy | gap to the upper bound (points) | pairs above the bound |",
        "|---|---|---|",
    ]
    for name, row in board.rows.items():
        gaps = [by_pair[(e["entry"], e["seed"])] - e[HEADLINE] for e in row.episodes]
        lines.append(f"| {label(name)} | {cell(stats.mean_ci(gaps))} | {len(above[name])} |")
    on_mean = {(b["entry"], b["seed"]): b["mean_bound_pct"] for b in bounds}
    estimated = board.mean_bound()["estimated_points_max"]
    lines += [
        "",
        "Bound on the mean: per (entry, seed), a number no expected headline of a policy not told the hidden classes "
        "can exceed when they are drawn from their priors and the readings from the sensor models (an episode can lie "
        "above it; the mean over many cannot). It is proved for targets with one or two UAVs in reach; for three or more, its "
        "part for the rise of a target's entropy after its lowest point is a Monte Carlo estimate (at most "
        f"{estimated:.2f} percentage points of a pair's bound). Per policy, the mean gap (bound on the mean minus headline, "
        "percentage points, over the pairs it played):",
        "",
        "| policy | gap to the bound on the mean (points) |",
        "|---|---|",
    ]
    for name, row in board.rows.items():
        gaps = [on_mean[(e["entry"], e["seed"])] - e[HEADLINE] for e in row.episodes]
        lines.append(f"| {label(name)} | {cell(stats.mean_ci(gaps))} |")
    return lines


def _gap_closed_lines(board: BoardData) -> list[str]:
    closed = board.gap_closed()
    if closed is None:
        return []
    entries = [e for e in board.played_entries() if any(e in r["entries"] for r in closed["rows"].values())]
    lines = [
        "",
        f"Share of the gap from {closed['base']} (0) to {label(closed['ceiling'])} (1, given the hidden classes: "
        "an empirical ceiling, not a fair competitor and not a bound) that each policy closes on the headline, "
        "over the (entry, seed) pairs all three played, overall and per entry:",
        "",
        "| policy | pairs | overall | " + " | ".join(entries) + " |",
        "|---" * (len(entries) + 3) + "|",
    ]
    for name, share in closed["rows"].items():
        cells = [_share_cell(share["entries"].get(e, math.nan)) for e in entries]
        lines.append(
            f"| {label(name)} | {share['pairs']} | {_share_cell(share['overall'])} | " + " | ".join(cells) + " |"
        )
    return lines


def _share_cell(value: float) -> str:
    return "–" if math.isnan(value) else f"{value:.2f}"


def _collision_lines(board: BoardData, statistics: dict[str, dict[str, Any]]) -> list[str]:
    lines = [
        "",
        "Collisions per episode by what was hit, and local minima detected per UAV-episode (APF settings only):",
        "",
        "| policy | " + " | ".join(COLLISION_KINDS) + " | local minima / UAV |",
        "|---" * (len(COLLISION_KINDS) + 2) + "|",
    ]
    for name in board.rows:
        s = statistics[name]["summary"]
        cells = [cell(s[f"collisions_{kind}"]) for kind in COLLISION_KINDS]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {cell(s['local_minima_per_uav'])} |")
    return lines


def _ablation_lines(board: BoardData) -> list[str]:
    """The APF ablation: each APF setting against apf_paper and apf_plus, paired by (entry, seed)."""
    settings = [n for n, row in board.rows.items() if apf_planner(n) is not None and row.source == f"built-in {n}"]
    if len(settings) < 2:
        return []
    pairs = board.pairs()
    lines = [
        "",
        "APF ablation, paired by (entry, seed) on the headline (percentage points; mean ± 95 % CI, pairs "
        "ahead/tied/behind), with pooled accuracy and collisions:",
        "",
        "| setting | attraction_min_value | escape_min_value | value_zeroing | − apf_paper | − apf_plus | accuracy | collisions |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in settings:
        planner = apf_planner(name) or {}
        diffs = []
        for base in ("apf_paper", "apf_plus"):
            p = pairs.get(f"{name} - {base}")
            if p is None and f"{base} - {name}" in pairs:
                q = pairs[f"{base} - {name}"]
                p = dict(q, difference=(-q["difference"][0], q["difference"][1]), ahead=q["behind"], behind=q["ahead"])
            diffs.append("–" if p is None else f"{cell(p['difference'])} ({p['ahead']}/{p['tied']}/{p['behind']})")
        s = board.rows[name].statistics()["summary"]
        lines.append(
            f"| {name} | {planner['attraction_min_value']:g} | {planner['escape_min_value']:g} | "
            f"{planner['value_zeroing']} | {diffs[0]} | {diffs[1]} | {cell(s['accuracy'])} | {cell(s['collisions'])} |"
        )
    return lines


def _density_levels(board: BoardData) -> list[dict[str, Any]]:
    played = set(board.played_entries())
    levels = [e for e in board.suite["entries"] if e.get("sweep") in ("density", "clutter") and e["name"] in played]
    return sorted(levels, key=lambda e: (e["sweep"], e.get("density_per_ha", 0)))


def _density_lines(board: BoardData) -> list[str]:
    """The density and clutter sweeps: per level played, the headline per policy and APF local
    minima per UAV-episode."""
    levels = _density_levels(board)
    if not levels:
        return []
    names = list(board.rows)
    apf = [n for n in names if apf_planner(n) is not None]
    lines = [
        "",
        "Density and clutter sweeps (fixed obstacles per hectare; maps = distinct layouts played): headline per "
        "policy, then local minima per UAV-episode for the APF settings:",
        "",
        "| entry | sweep | obstacles / ha | maps | "
        + " | ".join(names)
        + "".join(f" | minima {n}" for n in apf)
        + " |",
        "|---" * (4 + len(names) + len(apf)) + "|",
    ]
    for level in levels:
        of = {n: [e for e in board.rows[n].episodes if e["entry"] == level["name"]] for n in names}
        maps = len({e["layout_seed"] for episodes in of.values() for e in episodes})
        cells = [cell(stats.mean_ci([e[HEADLINE] for e in of[n]])) for n in names]
        cells += [cell(stats.mean_ci([e["local_minima_per_uav"] for e in of[n]])) for n in apf]
        lines.append(
            f"| {level['name']} | {level['sweep']} | {level.get('density_per_ha', 0):g} | {maps} | "
            + " | ".join(cells)
            + " |"
        )
    return lines


def _notes(board: BoardData) -> list[str]:
    lines: list[str] = []
    for name, row in board.rows.items():
        refit = {e["entry"]: e["target_slots"] for e in row.episodes if e.get("target_slots") is not None}
        if refit:
            played = ", ".join(f"{entry} ({slots})" for entry, slots in refit.items())
            lines += ["", f"{name} played {played} with that many target slots (`observation.target_slots`: the "
                      "nearest targets, extra slots masked), to fit its observation shape."]  # fmt: skip
        record = next((e["env_options"] for e in row.episodes if "env_options" in e), None) or {}
        options = ", ".join(f"{k} = {v}" for k, v in record.items() if k != "version")
        if options:
            lines += [
                "",
                f"{name} played every entry in the env it was trained in (its checkpoint's record): {options}.",
            ]
        if row.incompatible:
            reason = next(iter(row.incompatible.values()))
            lines += ["", f"{name} is incompatible with {', '.join(row.incompatible)}: {reason}"]
    sources = [f"{name}: {row.source}" for name, row in board.rows.items() if not row.source.startswith("built-in")]
    if sources:
        lines += ["", "Sources of the rows that are not built-in: " + "; ".join(sources) + "."]
    return lines


# ----------------------------------------------------------------------------- exports


def csv_episodes(board: BoardData) -> str:
    """One line per (policy, entry, seed): the episode's metrics (empty: undefined)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["policy", "entry", "seed", "layout_seed"] + EXPORTED)
    for name, row in board.rows.items():
        for e in row.episodes:
            values = ["" if isinstance(e[k], float) and math.isnan(e[k]) else repr(float(e[k])) for k in EXPORTED]
            writer.writerow(
                [name, e["entry"], e["seed"], "" if e.get("layout_seed") is None else e["layout_seed"]] + values
            )
    return out.getvalue()


def csv_summary(board: BoardData) -> str:
    """One line per policy: episodes, the headline's IQM and interval, each metric's mean and
    95 % t half-width."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    header = ["policy", "source", "episodes", "iqm_headline", "iqm_lower", "iqm_upper"]
    for key, _ in METRICS:
        header += [f"{key}_mean", f"{key}_ci95"]
    writer.writerow(header)
    for name, row in board.rows.items():
        s = row.statistics()
        values = list(s["iqm_headline"])
        for key, _ in METRICS:
            values += list(s["summary"][key])
        writer.writerow(
            [name, row.source, len(row.episodes)] + ["" if math.isnan(v) else repr(float(v)) for v in values]
        )
    return out.getvalue()


def _tex(text: str) -> str:
    for a, b in (("\\", r"\textbackslash{}"), ("&", r"\&"), ("%", r"\%"), ("_", r"\_"), ("#", r"\#"), ("$", r"\$")):
        text = text.replace(a, b)
    return text


def latex_table(board: BoardData) -> str:
    """A booktabs table: per policy the headline's IQM [95 % CI], mean ± CI, accuracy and
    collisions."""
    lines = [
        r"\begin{tabular}{lrlll}",
        r"\toprule",
        r"Policy & Episodes & Removed within budget, IQM [95\% CI] & Mean $\pm$ 95\% CI & Accuracy \\",
        r"\midrule",
    ]
    pm = r"$\pm$"
    for name, row in board.rows.items():
        s = row.statistics()
        mean = _tex(cell(s["summary"][HEADLINE])).replace("±", pm)
        accuracy = _tex(cell(s["summary"]["accuracy"])).replace("±", pm)
        lines.append(
            f"{_tex(label(name))} & {len(row.episodes)} & {_tex(interval_cell(s['iqm_headline']))} & {mean} & {accuracy} "
            + r"\\"
        )
    lines += [r"\bottomrule", r"\end{tabular}", ""]
    return "\n".join(lines)


def marl_eval(board: BoardData, env_name: str = "uav_info_env") -> dict[str, Any]:
    """marl-eval's raw-data JSON: environment → task (entry) → algorithm (row) → run (``run_<seed>``)
    → ``step_0`` with ``step_count`` (the episode's steps are not stored: the evaluation's
    index, 0) and each metric as a one-episode list, plus ``absolute_metrics``. Run and step names
    are the same in every row (a row's missing seed is a missing run)."""
    tasks: dict[str, dict[str, Any]] = {}
    for name, row in board.rows.items():
        for e in row.episodes:
            metrics = {k: [None if isinstance(e[k], float) and math.isnan(e[k]) else float(e[k])] for k in EXPORTED}
            runs = tasks.setdefault(e["entry"], {}).setdefault(name, {})
            runs[f"run_{e['seed']}"] = {"step_0": dict(step_count=0, **metrics), "absolute_metrics": metrics}
    return {env_name: tasks}
