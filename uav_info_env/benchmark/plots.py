"""The board's figures (matplotlib, Agg): per-entry bars with CIs and the upper bound, entropy
removed vs distance per policy, and the density sweep. Only what was played is drawn: no
figure is written without data."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..optional import require
from . import stats
from .board import BoardData
from .metrics import CURVE_DISTANCES, HEADLINE
from .policy import NOT_FAIR

__all__ = ["write_plots"]


def write_plots(board: BoardData, out: Path) -> list[Path]:
    """``entries.png``, ``entropy_vs_distance.png`` and (with a density entry played)
    ``density.png`` into ``out``; returns the files written."""
    matplotlib = require("matplotlib", "the board's plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n, row in board.rows.items() if row.episodes]
    played = set(board.played_entries())
    entries = [e for e in board.suite["entries"] if e["name"] in played]
    if not names or not entries:
        return []
    colours = plt.get_cmap("tab20")
    written: list[Path] = []

    def save(fig: Any, name: str) -> None:
        fig.tight_layout()
        written.append(out / name)
        fig.savefig(written[-1], dpi=120)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(max(6.0, 1.0 * len(entries)), 5.5))
    width = 0.8 / len(names)
    for i, name in enumerate(names):
        episodes = board.rows[name].episodes
        scores = [stats.mean_ci([e[HEADLINE] for e in episodes if e["entry"] == entry["name"]]) for entry in entries]
        xs = [j + (i - (len(names) - 1) / 2) * width for j in range(len(entries))]
        ax.bar(xs, [m for m, _ in scores], width, yerr=[0.0 if math.isnan(h) else h for _, h in scores], capsize=2,
               color=colours(i % 20), label=NOT_FAIR.get(name, name))  # fmt: skip
    bounds = board.bounds()
    if bounds:
        level = [stats.mean_ci([b[HEADLINE] for b in bounds if b["entry"] == entry["name"]])[0] for entry in entries]
        ax.hlines(level, [j - 0.45 for j in range(len(entries))], [j + 0.45 for j in range(len(entries))],
                  colors="black", linewidths=2, label="upper bound (by proof, mean)")  # fmt: skip
    ax.set_xticks(range(len(entries)))
    ax.set_xticklabels([e["name"] + (" *" if e.get("held_out") else "") for e in entries], rotation=40, ha="right")
    ax.set_ylabel("removed within budget (% of initial), mean ± 95 % CI")
    ax.set_title(f"Suite {board.suite['version']} per entry (* held-out)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, "entries.png")

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for i, name in enumerate(names):
        curves = np.array(
            [
                [100.0 * r / e["initial_entropy_bits"] for r in e["removed_at_distance_bits"]]
                for e in board.rows[name].episodes
            ]
        )
        ax.plot(CURVE_DISTANCES, curves.mean(axis=0), color=colours(i % 20), label=NOT_FAIR.get(name, name))
    ax.set_xlabel("distance flown per UAV (m)")
    ax.set_ylabel("entropy removed (% of initial), mean over episodes")
    ax.set_title(f"Entropy removed vs distance, suite {board.suite['version']} entries played")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, "entropy_vs_distance.png")

    sweep = sorted((e for e in entries if e.get("sweep") == "density"), key=lambda e: e.get("density_per_ha", 0))
    if sweep:
        fig, ax = plt.subplots(figsize=(9, 4.5))
        for i, name in enumerate(names):
            episodes = board.rows[name].episodes
            scores = [stats.mean_ci([e[HEADLINE] for e in episodes if e["entry"] == s["name"]]) for s in sweep]
            if all(math.isnan(m) for m, _ in scores):
                continue
            ax.errorbar([s.get("density_per_ha", 0) for s in sweep], [m for m, _ in scores],
                        yerr=[0.0 if math.isnan(h) else h for _, h in scores], marker="o", capsize=3,
                        color=colours(i % 20), label=NOT_FAIR.get(name, name))  # fmt: skip
        ax.set_xlabel("fixed obstacles per hectare")
        ax.set_ylabel("removed within budget (% of initial), mean ± 95 % CI")
        ax.set_title("Density sweep (fixed team)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        save(fig, "density.png")
    return written
