"""Every script's --help works without running it and shows each option's default."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Scripts run by path (examples, benchmarks) and modules run with -m (the training scripts of the
# package `baselines`, the benchmark's command line).
COMMANDS = {p.relative_to(ROOT).as_posix(): [str(p)] for folder in ("examples", "benchmarks") for p in sorted((ROOT / folder).glob("*.py"))}
COMMANDS.update({f"-m baselines.{p.stem}": ["-m", f"baselines.{p.stem}"] for p in sorted((ROOT / "baselines").glob("*.py")) if p.stem != "__init__"})
COMMANDS["-m uav_info_env.benchmark"] = ["-m", "uav_info_env.benchmark"]


@pytest.mark.parametrize("command", list(COMMANDS.values()), ids=list(COMMANDS))
def test_help_shows_every_default(command, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run(
        [sys.executable, *command, "--help"], cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("usage:")
    assert not (tmp_path / "out").exists()  # --help ran nothing
    # Every option that takes a value (not a flag, not --help) names its default.
    options = result.stdout.split("\noptions:\n", 1)[1]
    entries = re.split(r"\n(?=  -)", options)
    with_value = [e for e in entries if re.match(r"  --[\w-]+ [A-Z_]+", e)]
    assert with_value or "--" not in options.replace("--help", "")
    for entry in with_value:
        assert "(default:" in entry, f"{entry.split()[0]} shows no default"
