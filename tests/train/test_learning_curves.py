"""baselines/learning_curves.py: mean ± 95 % Student-t CI over training seeds per evaluation point."""

from __future__ import annotations

import csv
import math

import pytest
from baseline_scripts import load_baseline

CURVES = load_baseline("learning_curves")


def write_eval(path, rows):
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(
            [
                "agent_steps",
                "wall_s",
                "ppo_entropy_removed_bits",
                "ppo_entropy_removed_sd",
                "apf_entropy_removed_bits",
                "train_episode_return",
            ]
        )
        for steps, bits in rows:
            writer.writerow([steps, 1.0, bits, 0.0, 24.0, 0.0])


@pytest.mark.slow
def test_mean_and_t_interval_over_seeds_at_shared_points(tmp_path):
    paths = []
    # Three seeds; the third stopped before 200: only the shared points are curves.
    for i, rows in enumerate([[(100, 1.0), (200, 4.0)], [(100, 2.0), (200, 6.0)], [(100, 3.0)]]):
        paths.append(tmp_path / f"s{i}.csv")
        write_eval(paths[-1], rows)
    out = tmp_path / "curves.png"
    rows = CURVES.main([*map(str, paths), "--out", str(out)])
    assert [r["agent_steps"] for r in rows] == [100]
    # Values 1, 2, 3: mean 2, sample sd 1, t(0.975, 2) = 4.303.
    assert rows[0]["mean"] == pytest.approx(2.0)
    assert rows[0]["ci95"] == pytest.approx(4.303 / math.sqrt(3), rel=1e-3)
    assert rows[0]["apf"] == 24.0
    assert out.stat().st_size > 0 and out.with_suffix(".csv").exists()
    two = CURVES.main([str(paths[0]), str(paths[1]), "--out", str(out)])
    assert [r["agent_steps"] for r in two] == [100, 200]
    assert two[1]["ci95"] == pytest.approx(12.706 * math.sqrt(2) / math.sqrt(2), rel=1e-3)


def test_imitation_runs_are_curves_over_rounds_against_the_expert(tmp_path):
    paths = []
    for i, bits in enumerate([[5.0, 9.0], [7.0, 11.0], [6.0, 10.0]]):
        paths.append(tmp_path / f"imitate_{i}.csv")
        with open(paths[-1], "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(
                [
                    "round",
                    "samples",
                    "round_samples",
                    "train_loss",
                    "validation_loss",
                    "wall_s",
                    "entropy_removed_bits",
                    "expert_entropy_removed_bits",
                ]
            )
            for k, b in enumerate(bits):
                writer.writerow([k, 100 * (k + 1) + i, 100 + i, 0.1, 0.1, 1.0, b, 24.0])
    out = tmp_path / "curves.png"
    CURVES.main([str(p) for p in paths] + ["--out", str(out)])
    with open(out.with_suffix(".csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["round"]) for r in rows] == [0, 1]  # rounds shared although sample counts differ
    assert float(rows[1]["mean"]) == pytest.approx(10.0)
    assert float(rows[1]["ci95"]) == pytest.approx(4.302652729911275 * 1.0 / math.sqrt(3))  # t(0.975, 2) · sd / √n
    assert float(rows[0]["expert"]) == 24.0


@pytest.mark.slow
def test_every_counts_evaluations_a_few_steps_apart_at_one_point(tmp_path):
    """Runs that exclude dead UAVs' samples evaluate a few agent-steps past each multiple of
    --eval-every, a different few per seed: without --every they share only step 0."""
    write_eval(tmp_path / "s0.csv", [(0, 24.0), (300_111, 23.0), (600_416, 22.0)])
    write_eval(tmp_path / "s1.csv", [(0, 24.0), (300_127, 25.0), (600_096, 20.0)])
    files = [str(tmp_path / "s0.csv"), str(tmp_path / "s1.csv")]
    assert [r["agent_steps"] for r in CURVES.main([*files, "--out", str(tmp_path / "a.png")])] == [0]
    rows = CURVES.main([*files, "--every", "300000", "--out", str(tmp_path / "b.png")])
    assert [(r["agent_steps"], r["mean"]) for r in rows] == [(0, 24.0), (300_000, 24.0), (600_000, 21.0)]
    # Two evaluations near one multiple (the last rollout's and the final one): the nearer counts.
    write_eval(tmp_path / "s2.csv", [(0, 24.0), (300_500, 23.0), (300_100, 22.0), (310_000, 21.0)])
    rows = CURVES.main([str(tmp_path / "s2.csv"), "--every", "300000", "--out", str(tmp_path / "c.png")])
    assert [(r["agent_steps"], r["mean"]) for r in rows] == [(0, 24.0), (300_000, 22.0)]
