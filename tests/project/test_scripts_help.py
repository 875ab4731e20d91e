"""Every script's --help works without running it and shows each option's default, also with
none of the optional packages installed (a script then names its extra in one line when run)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# Scripts run by path (examples, benchmarks, the analyses in results/) and modules run with -m (the
# training scripts of the package `baselines`, those with a main guard, not the modules they
# share; the benchmark's command line).
COMMANDS = {
    p.relative_to(ROOT).as_posix(): [str(p)]
    for folder in ("examples", "benchmarks", "results/analyses")
    for p in sorted((ROOT / folder).glob("*.py"))
}
COMMANDS.update(
    {
        f"-m baselines.{p.stem}": ["-m", f"baselines.{p.stem}"]
        for p in sorted((ROOT / "baselines").glob("*.py"))
        if 'if __name__ == "__main__":' in p.read_text()
    }
)
COMMANDS["-m uav_info_env.benchmark"] = ["-m", "uav_info_env.benchmark"]


@pytest.mark.slow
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


OPTIONAL = [
    "torch", "stable_baselines3", "ray", "supersuit", "torchrl", "tensordict", "benchmarl", "matplotlib",
    "plotly", "imageio_ffmpeg", "tqdm", "rich", "rliable", "scipy", "pandas", "selenium", "moviepy",
]  # fmt: skip
BLOCKER = f"""
import importlib.abc, sys

class Blocked(importlib.abc.MetaPathFinder):
    # As if only the package's base dependencies were installed.
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {OPTIONAL!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
        return None

sys.meta_path.insert(0, Blocked())
"""


@pytest.fixture(scope="module")
def without_extras(tmp_path_factory) -> dict[str, str]:
    folder = tmp_path_factory.mktemp("no_extras")
    (folder / "sitecustomize.py").write_text(BLOCKER)
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(folder), str(ROOT)])}


@pytest.mark.slow
@pytest.mark.parametrize("command", list(COMMANDS.values()), ids=list(COMMANDS))
def test_help_works_without_the_optional_packages(command, without_extras, tmp_path):
    result = subprocess.run(
        [sys.executable, *command, "--help"], cwd=tmp_path, env=without_extras, capture_output=True, text=True, timeout=120
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith("usage:") and "options:" in result.stdout


def test_a_run_without_its_extra_names_the_extra_in_one_line(without_extras, tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "baselines.ppo", "--total-timesteps", "8"],
        cwd=tmp_path, env=without_extras, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert result.returncode == 1 and not result.stdout
    assert (
        result.stderr == "ppo.py needs torch, stable_baselines3, not installed here: pip install uav_info_env[train]\n"
    )
