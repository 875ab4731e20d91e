"""The shipped examples run and write their figures (smoke tests on the user-facing scripts)."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def run_example(name: str, cwd: Path) -> str:
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / name)],
        cwd=cwd,
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    return result.stdout


def numbers_after(label: str, out: str) -> list[float]:
    """The numbers on the printed line that starts with ``label``."""
    line = next(line for line in out.splitlines() if line.strip().startswith(label))
    return [float(x) for x in re.findall(r"(?<![\d.])-?\d+(?:\.\d+)?", line[len(label) + line.index(label) :])]


@pytest.mark.slow
def test_information_values_example(tmp_path):
    out = run_example("information_values.py", tmp_path)
    assert "3.6681" in out and "0.3603" in out and "0.7696" in out
    # Fig. 5 (in [5, 25], outside, middle min-max), against the paper's description: the wide
    # sensor is flat in the middle of the domain with slopes at the ends; the symbol variant
    # resolves in-range classes (0 bits) and leaves log2(235) = 7.877 bits outside; the uniform
    # variant (the paper's wording) is low in range and high outside; the confined variant is
    # flat (no information about any class, the paper's "not of great utility").
    wide = numbers_after("wide, gaussian", out)[1:]
    assert wide[3] - wide[2] < 0.01 and wide[0] < wide[2] - 0.05
    symbol = numbers_after("precise on [5, 25], symbol", out)
    assert symbol[0] < 0.01 and abs(symbol[1] - math.log2(235)) < 0.01
    uniform = numbers_after("precise on [5, 25], uniform", out)
    assert uniform[0] < uniform[1] - 2.0
    confined = numbers_after("precise on [5, 25], confined", out)
    assert abs(confined[0] - confined[1]) < 0.05
    for png in ("fig5_expected_entropy.png", "fig6_belief_after_reading.png"):
        assert (tmp_path / "out" / png).stat().st_size > 10_000


@pytest.mark.slow
def test_apf_examples_print_the_papers_behaviour(tmp_path):
    out = run_example("paper_cooperation.py", tmp_path)
    assert numbers_after("collisions", out) == [0.0]
    assert numbers_after("measurements", out)[0] >= 5
    out = run_example("paper_fig3_fig4.py", tmp_path)
    low, high = numbers_after("altitude flown", out)[:2]
    assert 0.5 < low < high < 30.0
    entropy = numbers_after("global entropy", out)
    assert entropy[0] == 80.0 and entropy[2] >= 9 and entropy[4] == 0  # measurements, collisions
    out = run_example("paper_fig7_wall.py", tmp_path)
    assert numbers_after("gradient navigation only:", out)[:2] == [0.0, 0.0]
    assert numbers_after("with minimum escaping:", out)[:2] == [1.0, 0.0]
    # Every first local minimum within d0 = 6 m of the wall's plane, none at the start.
    gaps = [float(m) for m in re.findall(r"s, (-?\d+\.\d) m from the wall", out)]
    assert len(gaps) == 4 and all(0.0 < g <= 6.0 for g in gaps), gaps
    for png in (
        "cooperation_paths.png",
        "cooperation_values.png",
        "fig3_path.png",
        "fig4_entropy.png",
        "fig7_wall.png",
    ):
        assert (tmp_path / "out" / png).stat().st_size > 10_000, png


def test_apf_baseline_script_runs(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            str(ROOT / "baselines" / "apf.py"),
            "--scenario",
            "paper_single",
            "--seeds",
            "2",
            "--set",
            "max_steps=200",
        ],
        cwd=tmp_path,
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert "mean over 2 seeds" in result.stdout


def run_training_example(name: str, *args: str, env: dict[str, str] | None = None) -> str:
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / name), *args],
        check=True, capture_output=True, text=True, timeout=600, env=env,
    )  # fmt: skip
    return result.stdout


@pytest.mark.slow
def test_torchrl_example_collects_and_updates():
    out = run_training_example("train_torchrl.py", "--frames", "200", "--frames-per-batch", "100", "--max-steps", "50")
    assert "frames 200: loss" in out and "400 agent-steps" in out


@pytest.mark.slow
def test_supersuit_sb3_example_trains_and_leaves_the_temp_folder_empty(tmp_path):
    # 100-step episodes (the example's default): deaths and step limits, no black_death_v3.
    # Its own temp folder, without the tests' SB3_LOGDIR: SB3's default logger would leave an
    # empty SB3-<time> folder there at every learn(). (torch keeps one cache folder of its own
    # there, torchinductor_<user>, reused by every run.)
    env = {k: v for k, v in os.environ.items() if k not in ("SB3_LOGDIR", "TORCHINDUCTOR_CACHE_DIR")}
    env["TMPDIR"] = str(tmp_path)
    out = run_training_example("train_supersuit_sb3.py", "--timesteps", "256", "--copies", "2", "--seed", "1", env=env)
    assert "SuperSuit + SB3 PPO" in out
    assert [p.name for p in tmp_path.iterdir() if not p.name.startswith("torchinductor_")] == []


@pytest.mark.slow
def test_rllib_example_trains_one_iteration():
    out = run_training_example("train_rllib.py", "--iterations", "1", "--env-runners", "0")
    assert "iteration 1: episode return" in out
