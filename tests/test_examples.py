"""The shipped examples run and write their figures (smoke tests on the user-facing scripts)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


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


def test_information_values_example(tmp_path):
    out = run_example("information_values.py", tmp_path)
    assert "3.6681" in out and "0.3603" in out and "0.7696" in out
    for png in ("fig5_expected_entropy.png", "fig6_belief_after_reading.png"):
        assert (tmp_path / "out" / png).stat().st_size > 10_000


def test_apf_examples_write_their_figures(tmp_path):
    out = run_example("paper_cooperation.py", tmp_path)
    assert "entropy" in out and "collisions" in out
    run_example("paper_fig3_fig4.py", tmp_path)
    run_example("paper_fig7_wall.py", tmp_path)
    for png in ("cooperation_paths.png", "cooperation_values.png", "fig3_path.png",
                "fig4_entropy.png", "fig7_wall.png"):
        assert (tmp_path / "out" / png).stat().st_size > 10_000, png


def test_apf_baseline_script_runs(tmp_path):
    result = subprocess.run(
        [sys.executable, str(ROOT / "baselines" / "apf.py"), "--scenario", "paper_single",
         "--seeds", "2", "--set", "max_steps=200"],
        cwd=tmp_path, check=True, capture_output=True, text=True, timeout=300,
    )
    assert "mean over 2 seeds" in result.stdout
