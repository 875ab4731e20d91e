"""The code on the page "Put your policy on the board" runs as written: the heuristic's class,
`evaluate` on it, and the page's command line with the example module."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "benchmark.md"


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", PAGE.read_text(), flags=re.S)


@pytest.mark.slow
def test_the_python_on_the_page_runs(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for code in blocks("python"):
        exec(compile(code, str(PAGE), "exec"), namespace)
    board = namespace["board"]
    assert [e["seed"] for e in board.rows["seek_uncertain"].episodes] == [0, 1, 2, 3]
    assert (tmp_path / "out" / "seek" / "LEADERBOARD.md").exists()
    # The page's class is the example's (one copy of the heuristic to keep true).
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import seek_uncertain

        ours = benchmark_row(seek_uncertain.SeekUncertain)
        assert ours == board.to_json()["episodes"]["seek_uncertain"]
    finally:
        sys.path.remove(str(ROOT / "examples"))


def benchmark_row(policy) -> list:
    from uav_info_env import benchmark

    board = benchmark.evaluate(policy, suite="v2", entries=["paper_heterogeneous"], seeds="0-3", name="seek_uncertain")
    return board.to_json()["episodes"]["seek_uncertain"]


@pytest.mark.slow
def test_the_command_on_the_page_runs(tmp_path: Path) -> None:
    command = next(b for b in blocks("bash") if "seek_uncertain:SeekUncertain" in b and "--merge" not in b)
    argv = command.replace("\\\n", " ").split()
    assert argv[0].startswith("PYTHONPATH=")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "examples"))
    result = subprocess.run([sys.executable, *argv[2:], "--max-steps", "50", "--no-progress"], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=300)  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "out" / "seek" / "leaderboard.json").exists()
