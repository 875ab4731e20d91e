"""The benchmark's BenchMARL adapter (``uav_info_env.benchmark.adapters.benchmarl_policy``), in the
virtualenv of ``make benchmarl-test``: a checkpoint written by a tiny MAPPO ``Experiment`` is
restored and plays its policy's deterministic actions (those of BenchMARL's own restored
experiment), an entry's seeds played together equal each seed played alone, and checkpoints
that cannot be restored are one-line ``PolicyError``s naming the file."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("benchmarl")

import torch  # noqa: E402
from benchmarl.algorithms import MappoConfig  # noqa: E402
from benchmarl.experiment import Experiment  # noqa: E402
from benchmarl.hydra_config import reload_experiment_from_file  # noqa: E402
from benchmarl.models import MlpConfig  # noqa: E402
from tensordict import TensorDict  # noqa: E402
from tiny_experiment import tiny_experiment_config  # noqa: E402
from torchrl.envs.utils import ExplorationType, set_exploration_type  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.benchmark import PolicyError, open_policy  # noqa: E402
from uav_info_env.benchmark.play import play_entry  # noqa: E402
from uav_info_env.suite import load_suite  # noqa: E402
from uav_info_env.train.benchmarl import UavTask  # noqa: E402

ENTRY = "paper_heterogeneous"
SEEDS = [0, 1, 2]


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory) -> Path:
    """The checkpoint at the end of one MAPPO iteration (120 frames) on paper_heterogeneous."""
    config = tiny_experiment_config(tmp_path_factory.mktemp("benchmarl"), checkpoint_at_end=True)
    experiment = Experiment(
        task=UavTask.PAPER_HETEROGENEOUS.get_task({"max_steps": 40}),
        algorithm_config=MappoConfig.get_from_yaml(),
        model_config=MlpConfig.get_from_yaml(),
        seed=0,
        config=config,
    )
    experiment.run()
    (path,) = (experiment.folder_name / "checkpoints").glob("checkpoint_*.pt")
    return path


def deterministic_actions(experiment: Experiment, observations: dict[str, np.ndarray]) -> np.ndarray:
    """BenchMARL's restored policy on one world's observations, in TorchRL's deterministic mode."""
    agents = experiment.group_map["uav"]
    obs = torch.as_tensor(np.stack([observations[a] for a in agents]), dtype=torch.float32)
    data = TensorDict({"uav": TensorDict({"observation": obs[None]}, batch_size=[1, len(agents)])}, batch_size=[1])
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        return experiment.policy(data)["uav", "action"][0].numpy()


def test_benchmarl_checkpoint_plays_its_policys_deterministic_actions(checkpoint: Path) -> None:
    reference = reload_experiment_from_file(str(checkpoint))
    policy = open_policy(checkpoint)
    assert policy.kind == "torchrl" and policy.name == f"benchmarl:{checkpoint.parent.parent.name}"
    assert checkpoint.name in policy.source
    envs = [uie.parallel_env(ENTRY, max_steps=40) for _ in SEEDS]
    actor = policy.make_actor(envs)
    observations = [env.reset(seed=s)[0] for env, s in zip(envs, SEEDS)]
    actor.reset(SEEDS)
    for _ in range(3):
        actions = actor.act(list(range(len(envs))), observations)
        for obs, acts in zip(observations, actions):
            expected = deterministic_actions(reference, obs)
            for j, agent in enumerate(reference.group_map["uav"]):
                np.testing.assert_allclose(acts[agent], np.clip(expected[j], -1, 1), rtol=1e-5, atol=1e-6)
        observations = [env.step(a)[0] for env, a in zip(envs, actions)]
    # A deterministic action, not a sample: opened twice, the same actions.
    again = open_policy(checkpoint).make_actor(envs).act([0], [envs[0].reset(seed=0)[0]])
    first = policy.make_actor(envs).act([0], [envs[0].reset(seed=0)[0]])
    for agent in first[0]:
        np.testing.assert_array_equal(first[0][agent], again[0][agent])


def test_benchmarl_checkpoint_batched_equals_alone(checkpoint: Path) -> None:
    policy = open_policy(checkpoint, "mappo")
    entry = next(e for e in load_suite("v2")["entries"] if e["name"] == ENTRY)
    together = play_entry(policy, entry, SEEDS, max_steps=30)
    for episode in together:
        (alone,) = play_entry(policy, entry, [episode["seed"]], max_steps=30)
        keys = sorted(k for k, v in alone.items() if isinstance(v, float))
        np.testing.assert_allclose([episode[k] for k in keys], [alone[k] for k in keys], rtol=1e-6)
        assert episode["distance_m"] > 0


def test_benchmarl_checkpoints_that_cannot_be_restored_are_policy_errors(checkpoint: Path, tmp_path: Path) -> None:
    # Without its experiment's config.pkl (the checkpoint file copied alone).
    (tmp_path / "a" / "checkpoints").mkdir(parents=True)
    alone = tmp_path / "a" / "checkpoints" / checkpoint.name
    shutil.copy(checkpoint, alone)
    with pytest.raises(
        PolicyError, match=rf"{alone.name}: a BenchMARL checkpoint without its experiment's config\.pkl"
    ):
        open_policy(alone)
    # Truncated.
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(checkpoint.read_bytes()[:2000])
    with pytest.raises(PolicyError, match=r"truncated\.pt: not a torch checkpoint") as info:
        open_policy(truncated)
    assert "\n" not in str(info.value)
    # A config.pkl that is not BenchMARL's.
    broken = tmp_path / "b" / "checkpoints" / checkpoint.name
    broken.parent.mkdir(parents=True)
    shutil.copy(checkpoint, broken)
    (tmp_path / "b" / "config.pkl").write_bytes(b"not a pickle")
    with pytest.raises(PolicyError, match=rf"{broken.name}: cannot restore the BenchMARL experiment") as info:
        open_policy(broken)
    assert "\n" not in str(info.value)
