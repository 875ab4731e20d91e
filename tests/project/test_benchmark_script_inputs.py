"""Bad values on the command line of the engine-speed scripts (`benchmarks/scaling.py`,
`benchmarks/profile_step.py`) are argparse errors naming the option, exit 2, before any work."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CASES = [
    ("scaling.py", ["--envs", "1,abc"], "--envs: expected an integer"),
    ("scaling.py", ["--envs", "0"], "--envs: must be >= 1"),
    ("scaling.py", ["--envs", ","], "--envs: expected at least one integer"),
    ("scaling.py", ["--uavs", "65"], "--uavs: must be <= 64"),
    ("scaling.py", ["--seconds", "nan"], "--seconds: must be finite"),
    ("scaling.py", ["--uav-envs", "-1"], "--uav-envs: must be >= 1"),
    ("scaling.py", ["--pair", "64"], "--pair: expected two sizes, the smaller first"),
    ("scaling.py", ["--pair", "1024,64"], "--pair: expected two sizes, the smaller first"),
    ("scaling.py", ["--rounds", "0"], "--rounds: must be >= 1"),
    ("profile_step.py", ["--seconds", "-1"], "--seconds: must be > 0"),
    ("profile_step.py", ["--case", "batch kinematic/3"], "--case: invalid choice"),
]


@pytest.mark.parametrize(("script", "argv", "named"), CASES, ids=[f"{c[0]} {' '.join(c[1])}" for c in CASES])
def test_a_bad_value_is_exit_2_naming_the_option(script, argv, named, tmp_path):
    result = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / script), *argv],
        cwd=tmp_path, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert named in result.stderr.strip().splitlines()[-1], result.stderr
    assert result.stdout == ""
