"""RLlib: the vectorised multi-agent env against the ParallelEnv (world 0 of the batch, same seeds
and actions, through collisions, truncation and the next-step reset), RLlib's own env checker,
and one iteration of ``baselines/rllib_ppo.py`` with 2 env runners on a small local Ray cluster."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ray.rllib")

from baseline_scripts import load_baseline  # noqa: E402
from ray.rllib.utils.pre_checks.env import check_multiagent_environments  # noqa: E402
from vector_cases import crash_scenario, scripted_actions  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.train.rllib import UavMultiAgentEnv, UavVectorMultiAgentEnv, sensor_groups  # noqa: E402

SEED, WORLDS = 7, 2


def dive(step: int, worlds: int, agents: int) -> np.ndarray:
    return np.tile([0.0, 0.0, -1.0, 0.0], (worlds, agents, 1))


# crash_scenario: 3 UAVs, 8-step limit, uav_0 of even worlds dives (episodes truncated, a UAV
# dies mid-episode); paper_single diving: the only UAV hits the ground (episodes terminated).
CASES = {
    "truncated": (crash_scenario(), {}, scripted_actions),
    "terminated": ("paper_single", {"dynamics": "kinematic"}, dive),
}


@pytest.mark.parametrize("case", list(CASES))
def test_vector_env_world_zero_is_the_parallel_env(case: str) -> None:
    scenario, args, actions_at = CASES[case]
    env = UavVectorMultiAgentEnv({"scenario": scenario, **args}, num_envs=WORLDS, seed=SEED)
    reference = uie.parallel_env(scenario, dead_uavs="remove", **args)  # RLlib drops dead agents
    episode = 0
    expected, _ = reference.reset(seed=SEED)
    observations, infos = env.reset(seed=SEED)
    assert len(observations) == len(infos) == WORLDS
    ended = crashed = terminated = 0
    step = 0
    while episode < 2:
        step += 1
        assert step < 1000, "two episodes should have ended"
        for agent, value in expected.items():
            np.testing.assert_array_equal(observations[0][agent], value, f"step {step} {agent}")
        assert set(observations[0]) == set(expected)
        actions = actions_at(step, WORLDS, env.batch.num_agents)
        world_actions = [{a: actions[i, env.possible_agents.index(a)] for a in observations[i]} for i in range(WORLDS)]
        observations, rewards, terminateds, truncateds, _ = env.step(world_actions)
        if not reference.agents:
            # The world ended at the last step: this step starts episode k + 1 (next-step reset).
            episode += 1
            expected, _ = reference.reset(seed=uie.episode_seed(SEED, episode))
            assert rewards[0] == dict.fromkeys(reference.possible_agents, 0.0)
            assert not any(terminateds[0].values()) and not any(truncateds[0].values())
            continue
        expected, ref_rewards, ref_terms, ref_truncs, _ = reference.step(
            {a: world_actions[0][a] for a in reference.agents}
        )
        assert rewards[0] == ref_rewards
        assert terminateds[0] == {**ref_terms, "__all__": not reference.agents and not any(ref_truncs.values())}
        assert truncateds[0] == {**ref_truncs, "__all__": not reference.agents and any(ref_truncs.values())}
        ended += not reference.agents
        crashed += bool(reference.agents) and any(ref_terms.values())
        terminated += terminateds[0]["__all__"]
    assert ended >= 2
    if case == "truncated":
        assert crashed >= 1 and terminated == 0
    else:
        assert terminated >= 2


def test_single_env_passes_rllibs_checker_and_groups_sensors() -> None:
    config = {"scenario": "paper_heterogeneous", "max_cycles": 20, "dynamics": "kinematic"}
    env = UavMultiAgentEnv(config)
    check_multiagent_environments(env)
    observations, _ = env.reset(seed=0)
    reference, _ = uie.parallel_env("paper_heterogeneous", max_steps=20, dynamics="kinematic").reset(seed=0)
    for agent in reference:
        np.testing.assert_array_equal(observations[agent], reference[agent])
    # paper_heterogeneous: one wide and one precise sensor.
    assert sensor_groups(config) == {"sensor_0": ["uav_0"], "sensor_1": ["uav_1"]}
    assert sensor_groups({"scenario": "paper_single"}) == {"sensor_0": ["uav_0"]}


@pytest.mark.slow
def test_rllib_ppo_script_one_iteration_with_two_env_runners(tmp_path: Path) -> None:
    script = load_baseline("rllib_ppo")
    rows = script.main(
        [
            "--iterations", "1", "--env-runners", "2", "--envs-per-runner", "2",
            "--batch", "400", "--minibatch", "100", "--epochs", "1", "--max-steps", "50",
            "--policies", "per-sensor", "--num-cpus", "2", "--object-store-mb", "100",
            "--out", str(tmp_path),
        ]
    )  # fmt: skip
    with open(tmp_path / "progress.csv", newline="") as handle:
        written = list(csv.DictReader(handle))
    assert len(rows) == len(written) == 1
    row = written[0]
    assert int(row["agent_steps"]) >= 400 and float(row["sample_agent_steps_per_s"]) > 0
    # 2 runners x 2 worlds, episodes truncated at 50 steps: every world finished one.
    assert int(row["episodes"]) >= 4 and np.isfinite(float(row["episode_return_mean"]))
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["env_runners"] == 2 and run["policies"] == "per-sensor"
    modules = tmp_path / "checkpoint" / "learner_group" / "learner" / "rl_module"
    assert sorted(p.name for p in modules.iterdir() if p.is_dir()) == ["sensor_0", "sensor_1"]

    # A module restored from the checkpoint acts on the env's observations.
    import torch
    from ray.rllib.core.rl_module.rl_module import RLModule

    module = RLModule.from_checkpoint(modules / "sensor_1")
    observations, _ = UavMultiAgentEnv({"scenario": "paper_heterogeneous"}).reset(seed=0)
    out = module.forward_inference({"obs": torch.as_tensor(observations["uav_1"][None])})
    assert out["action_dist_inputs"].shape == (1, 8)  # mean and log-std of 4 actions
