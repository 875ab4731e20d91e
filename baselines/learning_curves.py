"""Learning curves over training seeds: mean ± 95 % CI (Student t) of the entropy removed per
evaluation episode, and its interquartile mean (IQM) with a 95 % stratified bootstrap CI
(rliable, ``rl_stats.py``), from the ``eval.csv`` of several ``ppo.py`` runs of one config, with
APF's level on the same evaluation seeds.

    .venv/bin/python -m baselines.learning_curves out/final/entity_s{0,1,2}/eval.csv \
        --label "generalist_entity, 3 seeds" --out results/training_runs/final/learning_curves.png

The runs must share their evaluation points (same ``eval_every``; with ``--every N`` each
evaluation counts at the nearest multiple of N agent-steps, the nearest evaluation when two
share one: runs that exclude dead UAVs' samples evaluate a few agent-steps past each multiple, a
different few per seed, and once more after their last update); the table printed (and
written beside the PNG as CSV) gives, per point, the mean, the CI's half-width, the IQM and its
CI, and the seeds. ``imitate.py``'s ``imitate.csv`` files are read too: the points are then its
rounds (0: behaviour cloning), the reference line the expert's level on the same seeds.

    .venv/bin/python -m baselines.learning_curves out/iev_s{0,1,2}/imitate.csv --label "DAgger" \
        --out results/training_runs/dagger_velocity/learning_curves.png
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from uav_info_env.benchmark.stats import iqm_ci, mean_ci
from uav_info_env.cli import HelpFormatter


def read_eval(path: Path, every: int | None = None) -> dict[int, tuple[float, float]]:
    """agent-steps -> (PPO's mean entropy removed, APF's) of one run's eval.csv, each point at
    the nearest multiple of ``every`` when given (of two evaluations there, the nearer; the
    earlier at equal distances); for an ``imitate.csv``, round -> (the network's, the expert's)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if rows and "round" in rows[0]:
        return {
            int(r["round"]): (float(r["entropy_removed_bits"]), float(r["expert_entropy_removed_bits"])) for r in rows
        }
    points: dict[int, tuple[float, float]] = {}
    offsets: dict[int, int] = {}
    for row in rows:
        step = point = int(row["agent_steps"])
        if every is not None:
            point = round(step / every) * every
            if point in points and offsets[point] <= abs(step - point):
                continue
        points[point] = (float(row["ppo_entropy_removed_bits"]), float(row["apf_entropy_removed_bits"]))
        offsets[point] = abs(step - point)
    return points


def is_imitation(path: Path) -> bool:
    with open(path, newline="") as f:
        return "round" in (csv.DictReader(f).fieldnames or [])


def curves(runs: list[dict[int, tuple[float, float]]]) -> list[dict]:
    """Per evaluation point every run reached: mean, 95 % CI half-width (n/a for one run), IQM
    with its bootstrap CI, APF."""
    points = sorted(set.intersection(*(set(r) for r in runs)))
    rows = []
    for step in points:
        values = [r[step][0] for r in runs]
        mean, half = mean_ci(values)
        iqm, low, high = iqm_ci(values)
        rows.append(dict(agent_steps=step, mean=mean, ci95=half, iqm=iqm, iqm_low=low, iqm_high=high,
                         seeds=len(runs), apf=runs[0][step][1]))  # fmt: skip
    return rows


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("eval_csv", type=Path, nargs="+", help="eval.csv of each training seed")
    parser.add_argument("--label", default="PPO", help="legend label of the curve")
    parser.add_argument(
        "--out", type=Path, default=Path("out/learning_curves.png"), help="PNG to write (a CSV beside it)"
    )
    parser.add_argument(
        "--every", type=int, default=None,
        help="count each evaluation at the nearest multiple of this many agent-steps (the runs' --eval-every)",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.every is not None and args.every < 1:
        parser.error(f"--every: must be >= 1, got {args.every}")
    rows = curves([read_eval(p, args.every) for p in args.eval_csv])
    if not rows:
        parser.error("the runs share no evaluation point")
    imitation = {is_imitation(p) for p in args.eval_csv}
    if len(imitation) != 1:
        parser.error("give eval.csv files of ppo.py runs or imitate.csv files of imitate.py runs, not both")
    imitation = imitation.pop()
    step, reference = ("round", "expert") if imitation else ("agent-steps", "APF")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    names = {"agent_steps": "round", "apf": "expert"} if imitation else {}
    written = [{names.get(k, k): v for k, v in r.items()} for r in rows]
    with open(args.out.with_suffix(".csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(written[0]))
        writer.writeheader()
        writer.writerows(written)
    print(f"| {step} | entropy removed (bits), mean ± 95 % CI | IQM [95 % bootstrap CI] | seeds | {reference} |")
    print("|---|---|---|---|---|")
    for r in rows:
        ci = "n/a" if np.isnan(r["ci95"]) else f"{r['ci95']:.2f}"
        iqm = f"{r['iqm']:.2f} [{r['iqm_low']:.2f}, {r['iqm_high']:.2f}]"
        print(f"| {r['agent_steps']:,} | {r['mean']:.2f} ± {ci} | {iqm} | {r['seeds']} | {r['apf']:.2f} |")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.array([r["agent_steps"] for r in rows]) / (1 if imitation else 1e6)
    mean = np.array([r["mean"] for r in rows])
    half = np.nan_to_num(np.array([r["ci95"] for r in rows]))
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(x, mean, marker="o", label=args.label)
    ax.fill_between(x, mean - half, mean + half, alpha=0.25, label="95 % CI over seeds")
    ax.plot(x, [r["iqm"] for r in rows], marker=".", linestyle=":", label="IQM")
    ax.fill_between(x, [r["iqm_low"] for r in rows], [r["iqm_high"] for r in rows], alpha=0.15,
                    label="IQM's 95 % stratified bootstrap CI")  # fmt: skip
    ax.axhline(rows[0]["apf"], color="k", linestyle="--", label=f"{reference} (same evaluation seeds)")
    ax.set_xlabel("round (0: behaviour cloning)" if imitation else "agent-steps (millions)")
    ax.set_ylabel("entropy removed per evaluation episode (bits)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out} and {args.out.with_suffix('.csv')}")
    return rows


if __name__ == "__main__":
    main()
