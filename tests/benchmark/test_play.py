"""Playing: an entry's seeds side by side give the episodes of one seed at a time; a policy of
your own, from a module outside the checkout, is ranked through the command line and through
the API, in its per-world and its batched form; local processes and Ray give the serial run's
episodes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import uav_info_env as uie
from uav_info_env import benchmark
from uav_info_env.benchmark import load_suite, open_policy
from uav_info_env.benchmark.play import play_entry, run_episode
from uav_info_env.suite import entry_budgets, layout_seed, scenario_of

# A hand-written heuristic in a module of its own: fly to the target of the highest entropy in
# the observation (a (4,) accel action towards its relative position), in both forms.
HEURISTIC = textwrap.dedent(
    '''
    import numpy as np


    class Seek:
        """Per world: towards the most uncertain target in view."""

        def __init__(self, env):
            layout = env.layout
            slots = sorted({f.name.split("]")[0] + "]" for f in layout if f.name.startswith("targets[")})
            self.rel = [layout[f"{s}.relative_position"].slice for s in slots]
            self.entropy = [layout[f"{s}.entropy"].slice for s in slots]

        def reset(self, seed=None):
            pass

        def act_rows(self, rows):
            h = np.stack([rows[:, s][:, 0] for s in self.entropy], axis=1)
            best = np.argmax(h, axis=1)
            rel = np.stack([rows[:, s] for s in self.rel], axis=1)[np.arange(len(rows)), best]
            out = np.zeros((len(rows), 4), np.float32)
            out[:, :3] = np.clip(rel[:, :3] * 4.0, -1.0, 1.0)
            return out

        def __call__(self, observations):
            agents = list(observations)
            if not agents:
                return {}
            actions = self.act_rows(np.stack([observations[a] for a in agents]))
            return dict(zip(agents, actions))


    class BatchSeek(Seek):
        """The same, for every world of an entry in one call."""

        def act_batch(self, observations):
            worlds, agents, size = observations.shape
            return self.act_rows(observations.reshape(-1, size)).reshape(worlds, agents, 4)
    '''
)


@pytest.fixture()
def heuristic_module(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "outside"
    folder.mkdir()
    (folder / "seekpolicy.py").write_text(HEURISTIC)
    monkeypatch.syspath_prepend(str(folder))
    return folder


def one_at_a_time(spec: str, entry: dict, seed: int, max_steps: int) -> dict:
    policy = open_policy(spec)
    scenario = policy.scenario(scenario_of(entry, layout_seed(entry, seed)))
    env = uie.parallel_env(
        scenario=scenario, max_steps=min(max_steps, entry["max_steps"]), **policy.env_kwargs(scenario)
    )
    actor = policy.make_actor([env])

    class Single:  # the actor of one world, as a single-world policy
        def reset(self, seed=None):
            actor.reset([seed])

        def __call__(self, observations):
            return actor.act([0], [observations])[0]

    budget, time_budget = entry_budgets(entry)
    episode = run_episode(env, Single(), seed, budget, time_budget)
    episode["local_minima_per_uav"] = actor.local_minima_per_uav(0)
    return episode


def assert_same_episodes(batched: list[dict], alone: list[dict], exact: bool = True) -> None:
    assert len(batched) == len(alone)
    for a, b in zip(batched, alone):
        for key, value in b.items():
            if isinstance(value, float) and not exact:
                np.testing.assert_allclose(a[key], value, rtol=1e-6, atol=1e-9, equal_nan=True, err_msg=key)
            elif isinstance(value, float) and np.isnan(value):
                assert np.isnan(a[key]), key
            else:
                assert a[key] == value, (a["seed"], key)


@pytest.mark.slow
@pytest.mark.parametrize("spec", ["apf_plus", "random", "seekpolicy:Seek", "seekpolicy:BatchSeek"])
def test_side_by_side_equals_one_at_a_time(spec: str, heuristic_module: Path) -> None:
    entries = {e["name"]: e for e in load_suite()["entries"]}
    for name in ("paper_heterogeneous", "procedural_4uav"):  # one map, and a map per seed
        entry = entries[name]
        seeds = [0, 3, 5]
        batched = play_entry(open_policy(spec), entry, seeds, max_steps=120)
        alone = [one_at_a_time(spec, entry, s, 120) for s in seeds]
        for e in batched:
            del e["entry"], e["seed"], e["layout_seed"], e["target_slots"]
        assert_same_episodes(batched, alone)
    # The episodes differ by seed (the check is not of three copies of one episode).
    assert len({e["distance_m"] for e in batched}) == 3


def test_a_learned_policy_side_by_side_equals_one_at_a_time(ppo_checkpoint: Path) -> None:
    entry = next(e for e in load_suite()["entries"] if e["name"] == "procedural_4uav")  # refitted slots
    seeds = [1, 2, 4]
    batched = play_entry(open_policy(str(ppo_checkpoint)), entry, seeds, max_steps=80)
    assert all(e["target_slots"] is not None for e in batched)
    alone = [one_at_a_time(str(ppo_checkpoint), entry, s, 80) for s in seeds]
    for e in batched:
        del e["entry"], e["seed"], e["layout_seed"], e["target_slots"]
    # A forward pass over more rows may round the last bits differently (BLAS blocking).
    assert_same_episodes(batched, alone, exact=False)


def test_the_batched_form_is_called_once_per_step_for_every_world(heuristic_module: Path) -> None:
    import seekpolicy

    calls: list[tuple[int, ...]] = []

    class Counted(seekpolicy.BatchSeek):
        def act_batch(self, observations):
            calls.append(observations.shape)
            return super().act_batch(observations)

    entry = next(e for e in load_suite()["entries"] if e["name"] == "procedural_2uav")
    play_entry(open_policy(Counted), entry, [0, 1, 2, 3], max_steps=30)
    # 30 steps (3 s of flight: no episode ends sooner), one call each with the 4 worlds' 2 UAVs.
    assert len(calls) == 30 and all(shape[:2] == (4, 2) for shape in calls)


@pytest.mark.slow
def test_a_policy_from_outside_the_checkout_through_the_command_line(tmp_path: Path, heuristic_module: Path) -> None:
    out = tmp_path / "board"
    env = dict(os.environ, PYTHONPATH=str(heuristic_module))
    command = [sys.executable, "-m", "uav_info_env.benchmark", "--policy", "seekpolicy:BatchSeek", "--name", "seek",
               "--suite", "v2", "--entries", "paper_heterogeneous", "--seeds", "0-3", "--max-steps", "60",
               "--out", str(out), "--no-progress"]  # fmt: skip
    result = subprocess.run(command, cwd=heuristic_module, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads((out / "leaderboard.json").read_text())
    assert report["rows"]["seek"]["source"] == "seekpolicy:BatchSeek"
    assert [e["seed"] for e in report["episodes"]["seek"]] == [0, 1, 2, 3]
    assert "| seek | 4 (1/16 entries) |" in (out / "LEADERBOARD.md").read_text()
    # The same through the API.
    board = benchmark.evaluate("seekpolicy:BatchSeek", suite="v2", entries=["paper_heterogeneous"], seeds="0-3",
                               name="seek", max_steps=60)  # fmt: skip
    assert board.to_json()["episodes"]["seek"] == report["episodes"]["seek"]


@pytest.mark.slow
def test_local_processes_and_ray_give_the_serial_episodes(heuristic_module: Path) -> None:
    common = dict(entries=["paper_single", "procedural_2uav"], seeds="0-1", max_steps=40)
    policies = ["greedy", "seekpolicy:Seek"]
    serial = benchmark.evaluate(policies, **common).to_json()["episodes"]
    # Spawned workers import the user's module from the parent's import path.
    os.environ["PYTHONPATH"] = os.pathsep.join([str(heuristic_module), os.environ.get("PYTHONPATH", "")])
    try:
        assert benchmark.evaluate(policies, workers=2, **common).to_json()["episodes"] == serial
        ray = pytest.importorskip("ray")
        try:
            ray.init(
                num_cpus=2, include_dashboard=False, runtime_env={"env_vars": {"PYTHONPATH": os.environ["PYTHONPATH"]}}
            )
            assert benchmark.evaluate(policies, use_ray=True, **common).to_json()["episodes"] == serial
        finally:
            ray.shutdown()
    finally:
        os.environ["PYTHONPATH"] = os.environ["PYTHONPATH"].split(os.pathsep, 1)[1]
