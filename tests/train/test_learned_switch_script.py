"""baselines/learned_switch.py: collect records the look-ahead's scored choices per episode (one
file per entry and seed, skipped when there), fit writes parameters the engine and the board
accept and a report whose figures follow from the data, and bad input of either is refused with
one line and exit status 2, before any work."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from baselines import learned_switch
from uav_info_env.policies import read_switch_params

ROOT = Path(__file__).resolve().parents[2]
CONFIG = """
entries = ["paper_heterogeneous", "procedural_2uav"]
seeds = "100-102"
[lookahead]
rollouts = 2
candidates = 3
horizon = 20
"""


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "baselines.learned_switch", *args], cwd=ROOT, capture_output=True, text=True
    )


@pytest.fixture(scope="module")
def collected(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("switch")
    config = folder / "config.toml"
    config.write_text(CONFIG)
    done = run("collect", "--config", str(config), "--out", str(folder / "data"), "--workers", "1")
    assert done.returncode == 0, done.stderr
    assert "6 episodes to play" in done.stdout
    again = run("collect", "--config", str(config), "--out", str(folder / "data"), "--workers", "1")
    assert "0 episodes to play" in again.stdout, "finished episodes are played again"
    return folder / "data"


def test_collect_writes_one_file_of_scored_choices_per_episode(collected: Path) -> None:
    files = sorted(p.name for p in collected.glob("*.npz"))
    assert files == [f"{e}__{s}.npz" for e in ["paper_heterogeneous", "procedural_2uav"] for s in (100, 101, 102)]
    x, y, episode = learned_switch.load(collected)
    assert x.shape == (len(y), 16) and len(y) > 10
    assert np.isfinite(x).all() and np.isfinite(y).all()
    # Two candidates beyond the greedy's own: each choice's gains come in pairs of distinct goals.
    with np.load(collected / "procedural_2uav__100.npz") as data:
        assert (data["greedy_goal"] != data["candidate"]).all()
        assert (data["standard_error"] >= 0).all()
    assert set(np.unique(episode)) == set(range(6))


def test_fit_writes_parameters_the_board_plays_and_an_honest_report(collected: Path, tmp_path: Path) -> None:
    out, report = tmp_path / "switch.json", tmp_path / "report.json"
    fitted = run("fit", "--data", str(collected), "--out", str(out), "--report", str(report), "--epochs", "5")
    assert fitted.returncode == 0, fitted.stderr
    params = read_switch_params(out)
    assert params["candidates"] == 3 and len(params["network"]["hidden_weights"]) == 32
    figures = json.loads(report.read_text())
    x, y, episode = learned_switch.load(collected)
    validation = episode % 5 == 4
    assert figures["choices"] == len(y) and figures["validation_choices"] == int(validation.sum())
    assert figures["mean_gain_bits"] == pytest.approx(float(y.mean()))
    assert figures["validation_gain_of_the_rollouts_own_switches_bits"] == pytest.approx(
        float(y[validation & (y > 0)].sum())
    )
    # The chosen margin is the one whose switches gained most on validation.
    gains = figures["validation_gain_of_switches_bits"]
    assert gains[str(figures["margin"])] == max(gains.values())


@pytest.mark.parametrize(
    ("config", "message"),
    [
        ('entries = ["heldout_dense"]', "held out"),
        ('entries = ["nowhere"]', "no such entry"),
        ('seeds = "3-5"', "seeds"),
        ('seeds = "x"', "seed"),
        ("colour = 1", "unknown keys"),
        ("[lookahead]\nrollouts = 5000", "rollouts"),
        ("lookahead = 3", "lookahead"),
    ],
)
def test_bad_collect_input_is_one_line_and_exit_2(tmp_path: Path, config: str, message: str) -> None:
    path = tmp_path / "config.toml"
    path.write_text(config)
    done = run("collect", "--config", str(path), "--out", str(tmp_path / "out"))
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists(), "work was done before the input was checked"


def test_bad_fit_input_is_one_line_and_exit_2(collected: Path, tmp_path: Path) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    for args, message in [
        (["--data", str(empty)], "no recorded choices"),
        (["--data", str(collected), "--hidden", "0"], "--hidden"),
        (["--data", str(collected), "--learning-rate", "nan"], "--learning-rate"),
    ]:
        done = run("fit", *args, "--out", str(tmp_path / "p.json"))
        assert done.returncode == 2 and message in done.stderr, done.stderr
    few = tmp_path / "few"
    few.mkdir()
    for path in sorted(collected.glob("*.npz"))[:3]:
        (few / path.name).write_bytes(path.read_bytes())
    done = run("fit", "--data", str(few), "--out", str(tmp_path / "p.json"))
    assert done.returncode == 2 and "five episodes" in done.stderr
    assert not (tmp_path / "p.json").exists()
