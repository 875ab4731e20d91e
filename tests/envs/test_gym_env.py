"""The Gymnasium single-agent env against Gymnasium's own checker."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence

import uav_info_env as uie
from uav_info_env import ParameterError, StateError
from uav_info_env.render.window import HeadlessRenderWarning


class HoldStill:
    """Zero command for every other live agent; counts its calls and resets."""

    def __init__(self, learner="uav_0"):
        self.learner, self.calls, self.resets = learner, 0, []

    def reset(self, seed=None):
        self.resets.append(seed)

    def __call__(self, observations):
        self.calls += 1
        return {a: np.zeros(4, np.float32) for a in observations if a != self.learner}


def make(**kwargs):
    kwargs.setdefault("max_steps", 30)
    kwargs.setdefault("dynamics", "kinematic")
    return gym.make(uie.ENV_ID, **kwargs)


@pytest.mark.parametrize("scenario,agent", [("paper_single", "uav_0"), ("paper_heterogeneous", "uav_1")])
def test_check_env_passes_with_warnings_as_errors(scenario, agent):
    env = make(scenario=scenario, agent=agent, other_policy=HoldStill(agent), render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # The checker also renders in "human" mode; without a display that warns by design
        # (tests/render/test_visualisation.py).
        warnings.simplefilter("ignore", HeadlessRenderWarning)
        check_env(env.unwrapped)


def test_check_env_without_its_render_check_passes_with_every_warning_an_error():
    env = make(scenario="paper_heterogeneous", agent="uav_1", other_policy=HoldStill("uav_1"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def test_learner_drives_its_uav_and_others_follow_their_policy():
    others = HoldStill()
    env = make(scenario="paper_heterogeneous", other_policy=others)
    observation, info = env.reset(seed=3)
    assert others.resets and env.observation_space.contains(observation)
    start = env.unwrapped.world.configurations().copy()
    for _ in range(10):
        observation, reward, terminated, truncated, info = env.step(np.array([1, 0, 0, 0], np.float32))
    q = env.unwrapped.world.configurations()
    assert others.calls == 10
    assert q[0, 0] > start[0, 0] + 0.1  # the learner flew +x
    assert np.allclose(q[1, :3], start[1, :3], atol=1e-6)  # the other held still (kinematic)
    assert isinstance(reward, float) and isinstance(info["total_information_gain"], float)


def test_truncation_and_stepping_after_the_end():
    env = make(scenario="paper_heterogeneous", other_policy=HoldStill(), max_steps=4)
    env.reset(seed=0)
    for _ in range(4):
        *_, terminated, truncated, _ = env.step(np.zeros(4, np.float32))
    assert truncated and not terminated
    with pytest.raises(StateError, match="reset"):
        env.unwrapped.step(np.zeros(4, np.float32))


def test_learner_collision_terminates():
    env = make(scenario="paper_heterogeneous", other_policy=HoldStill(), max_steps=500)
    env.reset(seed=0)
    terminated = False
    steps = 0
    while not terminated:
        _, reward, terminated, truncated, info = env.step(np.array([0, 0, -1, 0], np.float32))
        steps += 1
        assert not truncated
    assert reward == pytest.approx(-10.0)  # the scenario's default collision penalty
    assert env.unwrapped.metrics()["collisions"] == 1


def test_same_seed_same_episode():
    a = make(scenario="paper_heterogeneous", other_policy=HoldStill())
    b = make(scenario="paper_heterogeneous", other_policy=HoldStill())
    assert data_equivalence(a.reset(seed=12), b.reset(seed=12))
    a.action_space.seed(1)
    b.action_space.seed(1)
    for _ in range(20):
        assert data_equivalence(a.step(a.action_space.sample()), b.step(b.action_space.sample()))


def test_bad_arguments():
    with pytest.raises(ParameterError, match="uav_5"):
        make(scenario="paper_heterogeneous", agent="uav_5")
    with pytest.raises(ParameterError, match="other_policy"):
        make(scenario="paper_heterogeneous", other_policy="telepathy").reset(seed=0)
    with pytest.raises(StateError, match="reset"):
        make(scenario="paper_single").unwrapped.step(np.zeros(4, np.float32))


def test_default_other_policy_is_the_apf_planner():
    policies = pytest.importorskip(
        "uav_info_env.policies", reason="the APF policy module has not landed on this branch yet"
    )
    env = make(scenario="paper_heterogeneous", max_steps=10)
    env.reset(seed=0)
    assert isinstance(env.unwrapped._other_policy, policies.APFPolicy)
    for _ in range(10):
        env.step(np.zeros(4, np.float32))
