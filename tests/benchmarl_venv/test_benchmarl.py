"""BenchMARL's runner on the env's BenchMARL tasks (uav_info_env/train/benchmarl.py), in the
virtualenv of ``make benchmarl-test`` (BenchMARL 1.5.2 pins torchrl<0.12): one MAPPO iteration on
a suite entry, and the task's specs against the ParallelEnv's own spaces."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("benchmarl")

from benchmarl.algorithms import MappoConfig  # noqa: E402
from benchmarl.experiment import Experiment, ExperimentConfig  # noqa: E402
from benchmarl.models import MlpConfig  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.train.benchmarl import UavTask, suite_task  # noqa: E402

FRAMES = 120
SUITE = Path(__file__).resolve().parents[2] / "baselines" / "suite_v1.toml"


def small_config(tmp_path) -> ExperimentConfig:
    config = ExperimentConfig.get_from_yaml()
    config.sampling_device = config.train_device = config.buffer_device = "cpu"
    config.max_n_iters, config.max_n_frames = 1, None
    config.on_policy_collected_frames_per_batch = FRAMES
    config.on_policy_n_envs_per_worker = 1
    config.on_policy_n_minibatch_iters = 1
    config.on_policy_minibatch_size = FRAMES // 2
    config.evaluation, config.render, config.loggers = False, False, []
    config.checkpoint_interval, config.checkpoint_at_end = 0, False
    config.save_folder = str(tmp_path)
    return config


def test_task_specs_are_the_envs_spaces() -> None:
    task = suite_task("paper_heterogeneous", SUITE, max_steps=30, dynamics="kinematic")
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
        task=suite_task("paper_heterogeneous", SUITE, max_steps=40, dynamics="kinematic"),
        algorithm_config=MappoConfig.get_from_yaml(),
        model_config=MlpConfig.get_from_yaml(),
        seed=0,
        config=small_config(tmp_path),
    )
    experiment.run()
    assert experiment.n_iters_performed == 1 and experiment.total_frames == FRAMES
