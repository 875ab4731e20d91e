"""results/analyses/hidden_views.py: a UAV's decision classified by what it sees of the targets it
still needs, checked on hand-made views and on a world whose geometry decides them; the script
plays suite episodes and refuses bad input with one line."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hidden_target_world import HIDDEN_TARGET_WORLD

import uav_info_env as u
from uav_info_env._core import World

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "results" / "analyses" / "hidden_views.py"
sys.path.insert(0, str(SCRIPT.parent))

import hidden_views  # noqa: E402

B = np.array


@pytest.mark.parametrize(
    ("needed", "in_fov", "line_of_sight", "kind"),
    [
        ([True, True], [True, True], [False, True], "clear"),  # one needed target is readable
        ([True, False], [True, True], [False, True], "hidden"),  # the readable one is not needed
        ([True, True], [False, False], [True, True], "elsewhere"),  # nothing in view
        ([False, False], [True, True], [False, False], "elsewhere"),  # nothing needed
    ],
)
def test_classify(needed, in_fov, line_of_sight, kind) -> None:
    assert hidden_views.classify(B(needed), B(in_fov), B(line_of_sight)) == kind


def test_count_views_follows_the_geometry_and_the_readings() -> None:
    world = World(u.Scenario.from_toml(HIDDEN_TARGET_WORLD))
    world.reset(0)
    counts: Counter = Counter()
    hidden_views.count_views(world, counts)
    assert counts == Counter(clear=1)
    world.step(np.zeros((1, 4)))  # reads the visible target; the hidden one stays unread
    assert world.measured_by()[0].tolist() == [True, False]
    hidden_views.count_views(world, counts)
    assert counts == Counter(clear=1, hidden=1)


def test_the_script_plays_the_suites_episodes(tmp_path: Path) -> None:
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--policy", "informative_greedy", "--policy", "greedy"]
        + ["--entries", "clutter_3", "--seeds", "0", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    result = json.loads((out / "hidden_views.json").read_text())
    assert set(result) == {"informative_greedy", "greedy"}
    for rows in result.values():
        row = rows["clutter_3"]
        assert row["episodes"] == 1 and row["uav_decisions"] > 0
        assert sum(row[k] for k in hidden_views.KINDS) == pytest.approx(1.0)
        assert rows["all"]["uav_decisions"] == row["uav_decisions"]


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["--policy", "no_such_policy"], "no_such_policy"),
        (["--policy", "greedy", "--entries", "nowhere"], "nowhere"),
        (["--policy", "greedy", "--policy", "greedy"], "share a row name"),
    ],
)
def test_bad_input_is_one_line(tmp_path: Path, args: list[str], named: str) -> None:
    done = subprocess.run(
        [sys.executable, str(SCRIPT), *args, "--out", str(tmp_path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2
    assert named in done.stderr and "Traceback" not in done.stderr
