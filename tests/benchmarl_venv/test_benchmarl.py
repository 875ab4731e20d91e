"""BenchMARL's runner on the env's BenchMARL tasks (uav_info_env/train/benchmarl.py), in the
virtualenv of ``make benchmarl-test`` (BenchMARL 1.5 pins torchrl<0.12) with the package's wheel
installed: one MAPPO iteration on a suite entry, the task's specs against the ParallelEnv's own
spaces, ``make_env(wrapper="benchmarl")``, and a MAPPO run started from BenchMARL's own Hydra
command line (``python -m benchmarl.run ... task=uav_info/<entry>``), which finds the tasks
through the wheel's Hydra plugin."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytest.importorskip("benchmarl")

from benchmarl.algorithms import MappoConfig  # noqa: E402
from benchmarl.experiment import Experiment  # noqa: E402
from benchmarl.models import MlpConfig  # noqa: E402
from tiny_experiment import FRAMES, tiny_experiment_config  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.suite import load_suite  # noqa: E402
from uav_info_env.train.benchmarl import UavTask, UavTaskClass, suite_task, task_names  # noqa: E402


def test_task_specs_are_the_envs_spaces() -> None:
    task = suite_task("paper_heterogeneous", max_steps=30, dynamics="kinematic")
    env = task.get_env_fun(1, True, 0, "cpu")()
    reference = uie.parallel_env("paper_heterogeneous", max_steps=30)
    assert task.group_map(env) == {"uav": reference.possible_agents}
    assert task.max_steps(env) == 30
    size = reference.observation_space("uav_0").shape[0]
    assert tuple(task.observation_spec(env)["uav", "observation"].shape) == (2, size)
    assert tuple(task.state_spec(env)["state"].shape) == reference.state_space.shape
    assert tuple(task.action_spec(env)["uav", "action"].shape) == (2, 4)
    assert set(task.info_spec(env)["uav", "info"].keys()) >= {"information_gain", "collided"}
    assert UavTask.PAPER_WALL.get_task({"max_steps": 5}).config == {"scenario": "paper_wall", "max_steps": 5}


def test_one_mappo_iteration_on_a_suite_entry(tmp_path) -> None:
    experiment = Experiment(
        task=suite_task("paper_heterogeneous", max_steps=40, dynamics="kinematic"),
        algorithm_config=MappoConfig.get_from_yaml(),
        model_config=MlpConfig.get_from_yaml(),
        seed=0,
        config=tiny_experiment_config(tmp_path),
    )
    experiment.run()
    assert experiment.n_iters_performed == 1 and experiment.total_frames == FRAMES


def test_make_env_builds_the_task_with_the_env_options() -> None:
    task = uie.make_env("paper_single", wrapper="benchmarl", max_steps=12, dynamics="kinematic")
    assert isinstance(task, UavTaskClass)
    env = task.get_env_fun(1, True, 0, "cpu")()
    assert task.max_steps(env) == 12 and task.group_map(env) == {"uav": ["uav_0"]}


def test_a_per_seed_entry_gets_the_map_of_the_experiments_seed() -> None:
    task = suite_task("procedural_2uav", max_steps=5)
    first, again, other = (task.get_env_fun(1, True, seed, "cpu")()._env for seed in (0, 0, 1))
    assert first.scenario.to_dict() == again.scenario.to_dict() != other.scenario.to_dict()


def test_every_suite_v2_entry_is_a_command_line_task() -> None:
    assert task_names() == sorted(f"uav_info/{e['name']}" for e in load_suite("v2")["entries"])


def test_an_unknown_entry_lists_the_suites() -> None:
    with pytest.raises(uie.ParameterError, match="entries: .*paper_wall"):
        suite_task("paper_tower")


def test_mappo_from_benchmarls_command_line(tmp_path) -> None:
    # A clean environment and an empty folder: the installed wheel, not the checkout, is imported,
    # and Hydra finds its plugin in the virtualenv's hydra_plugins.
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONSAFEPATH")}
    where = subprocess.run(
        [sys.executable, "-c", "import uav_info_env, hydra_plugins.uav_info_env_searchpath as p; print(uav_info_env.__file__, p.__file__)"],
        cwd=tmp_path, env=env, capture_output=True, text=True, check=True,
    ).stdout.split()  # fmt: skip
    assert all(path.startswith(sys.prefix) for path in where), where
    overrides = [
        "algorithm=mappo", "task=uav_info/paper_heterogeneous", "task.max_steps=30", "task.dynamics=kinematic",
        "experiment.max_n_iters=1", "experiment.max_n_frames=null",
        f"experiment.on_policy_collected_frames_per_batch={FRAMES}", "experiment.on_policy_n_envs_per_worker=1",
        "experiment.on_policy_n_minibatch_iters=1", f"experiment.on_policy_minibatch_size={FRAMES // 2}",
        "experiment.evaluation=false", "experiment.render=false", "experiment.loggers=[csv]",
        "experiment.create_json=false", f"experiment.save_folder={tmp_path}", f"hydra.run.dir={tmp_path / 'hydra'}",
    ]  # fmt: skip
    run = subprocess.run(
        [sys.executable, "-m", "benchmarl.run", *overrides], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "Task: uav_info/paper_heterogeneous" in run.stdout
    assert "max_steps: 30" in run.stdout and "entry: paper_heterogeneous" in run.stdout
    # The experiment ran its iteration: the csv logger wrote the collection's reward.
    logged = list(tmp_path.glob("mappo_paper_heterogeneous_*/**/*.csv"))
    assert logged, sorted(str(p) for p in tmp_path.rglob("*"))[:40]
