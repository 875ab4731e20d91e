"""A world over from its reset (every sensor reads every class alike: nothing can be learned) in
every front end: the PettingZoo envs start with no agents, the Gymnasium env and the vector envs
end the episode at the first step with reward 0, and the batch auto-resets it by its mode."""

from __future__ import annotations

import numpy as np
import pytest

import uav_info_env as u
from uav_info_env import StateError
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv

_SENSOR = 'sensor = { kind = "table", matrix = [[0.2, 0.3, 0.5], [0.2, 0.3, 0.5], [0.2, 0.3, 0.5]] }'


def uninformative() -> u.Scenario:
    uavs = [f"[[uavs]]\nposition = [{x}, 5.0, 2.0]\n{_SENSOR}" for x in (5.0, 9.0)]
    return u.Scenario.from_toml(
        "num_classes = 3\nmax_steps = 50\nworkspace = { min = [0.0, 0.0, 0.0], max = [40.0, 40.0, 15.0] }\n"
        + "\n".join(uavs)
        + "\n[[targets]]\nposition = [20.0, 20.0, 1.0]\n"
    )


def test_the_world_is_over_at_its_reset():
    world = u.World(uninformative())
    world.reset(0)
    assert world.terminated and not world.truncated


def test_parallel_env_starts_with_no_agents_and_observes_every_agent():
    env = u.parallel_env(uninformative())
    observations, infos = env.reset(seed=0)
    assert env.agents == []
    assert set(observations) == set(infos) == set(env.possible_agents)
    assert all(env.observation_space(a).contains(o) for a, o in observations.items())
    with pytest.raises(StateError, match="ended"):
        env.step({})
    # An informative world of the same layout starts with every agent.
    env = u.parallel_env("paper_heterogeneous")
    env.reset(seed=0)
    assert env.agents == env.possible_agents


def test_aec_env_starts_with_no_agents():
    env = u.env(uninformative())
    env.reset(seed=0)
    assert env.agents == [] and list(env.agent_iter()) == []
    assert env.terminations == env.truncations == env.rewards == {}
    with pytest.raises(StateError, match="ended"):
        env.step(None)
    env.reset(seed=1)  # and resets again
    assert env.agents == []


def test_gymnasium_env_ends_at_its_first_step_with_reward_0():
    env = u.UavEnv(uninformative())
    observation, _ = env.reset(seed=0)
    assert env.observation_space.contains(observation)
    stepped, reward, terminated, truncated, _ = env.step(env.action_space.sample())
    assert (reward, terminated, truncated) == (0.0, True, False)
    np.testing.assert_array_equal(stepped, observation)
    with pytest.raises(StateError):
        env.step(env.action_space.sample())


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_vector_envs_end_at_the_first_step_and_reset(mode):
    batch = UavBatchEnv(uninformative(), 3, autoreset_mode=mode)
    batch.reset(seed=0)
    _, rewards, terminated, truncated, info = batch.step(np.zeros((3, 2, 4)))
    assert not rewards.any() and terminated.all() and not truncated.any()
    assert info["episode_over"].all() and info["reset"].all() == (mode == "same_step")
    _, _, terminated, _, info = batch.step(np.full((3, 2, 4), np.nan))  # no agent acts: not checked
    assert info["reset"].all() and terminated.all() == (mode == "same_step")
    single = UavVectorEnv(uninformative(), 2, autoreset_mode=mode)
    single.reset(seed=0)
    _, rewards, terminated, truncated, _ = single.step(np.zeros((2, 4)))
    assert not rewards.any() and terminated.all() and not truncated.any()
