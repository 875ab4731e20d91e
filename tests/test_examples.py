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
