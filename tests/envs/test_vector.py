"""The vector APIs against independent references: N single ``World``s seeded
``(episode_seed(seed, k), i)`` stepped with the same actions, 1 vs 2 threads, Gymnasium's
auto-reset rules and SB3's VecEnv contract."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from vector_cases import crash_scenario, scripted_actions

from uav_info_env import ActionError, Scenario, World
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv, episode_seed

N, SEED = 4, 11


class SingleWorld:
    """One world, auto-reset by hand per the documented next_step rule."""

    def __init__(self, scenario: Scenario, seed: int, index: int) -> None:
        self.world, self.seed, self.index, self.episode = World(scenario), seed, index, 0
        self.world.reset(seed, env_index=index)
        self.pending = False

    def step(self, actions: np.ndarray) -> dict:
        r = self.world.num_uavs
        if self.pending:
            self.pending = False
            self.episode += 1
            self.world.reset(episode_seed(self.seed, self.episode), env_index=self.index)
            return {
                "obs": self.world.observe(),
                "rewards": np.zeros(r),
                "reset": True,
                "terminated": np.zeros(r, bool),
                "active": np.zeros(r, bool),
            }
        alive = self.world.alive()
        result = self.world.step(actions)
        self.pending = result["terminated"] or result["truncated"]
        return {
            "obs": self.world.observe(),
            "rewards": np.where(alive, result["rewards"], 0.0),
            "reset": False,
            "terminated": ~self.world.alive() | result["terminated"],
            "active": alive,
        }


@pytest.mark.parametrize("dynamics", ["kinematic", "full"])
def test_batch_equals_single_worlds_with_the_same_seeds(dynamics: str) -> None:
    scenario = crash_scenario(dynamics)
    env = UavBatchEnv(scenario, N, seed=0, threads=2)
    observations, _ = env.reset(SEED)
    singles = [SingleWorld(scenario, SEED, i) for i in range(N)]
    for i, single in enumerate(singles):
        np.testing.assert_array_equal(observations[i], single.world.observe())
    resets = dead = 0
    for step in range(20):
        actions = scripted_actions(step, N, env.num_agents)
        observations, rewards, terminated, truncated, info = env.step(actions)
        for i, single in enumerate(singles):
            expected = single.step(actions[i])
            np.testing.assert_array_equal(observations[i], expected["obs"], f"world {i} step {step}")
            np.testing.assert_array_equal(rewards[i], expected["rewards"])
            np.testing.assert_array_equal(terminated[i], expected["terminated"])
            np.testing.assert_array_equal(info["active"][i], expected["active"])
            assert info["reset"][i] == expected["reset"]
            resets += expected["reset"]
            dead += int(np.sum(expected["terminated"] & ~expected["active"]))
    assert resets >= N and dead > 0


def run_batch(threads: int) -> list[np.ndarray]:
    env = UavBatchEnv(crash_scenario("full"), 5, seed=SEED, autoreset_mode="same_step", threads=threads)
    record = [env.reset(SEED)[0].copy()]
    for step in range(15):
        obs, rewards, terminated, truncated, info = env.step(scripted_actions(step, 5, env.num_agents))
        record += [obs.copy(), rewards.copy(), terminated.copy(), info["final_observation"].copy()]
    return record


def test_one_and_two_threads_are_identical() -> None:
    for a, b in zip(run_batch(1), run_batch(2), strict=True):
        np.testing.assert_array_equal(a, b)


def test_same_step_returns_the_final_observation_separately() -> None:
    scenario = crash_scenario()
    env = UavBatchEnv(scenario, N, seed=SEED, autoreset_mode="same_step")
    singles = [SingleWorld(scenario, SEED, i) for i in range(N)]
    for step in range(9):
        actions = scripted_actions(step, N, env.num_agents)
        obs, rewards, terminated, truncated, info = env.step(actions)
        for i, single in enumerate(singles):
            expected = single.step(actions[i])
            if info["reset"][i]:
                np.testing.assert_array_equal(info["final_observation"][i], expected["obs"])
                expected = single.step(actions[i])  # the hand-made reset
                np.testing.assert_array_equal(obs[i], expected["obs"])
    assert truncated.shape == (N, env.num_agents)


def test_nan_action_names_world_and_agent() -> None:
    env = UavBatchEnv(crash_scenario(), N, seed=SEED)
    actions = np.zeros((N, env.num_agents, 4), dtype=np.float32)
    actions[3, 1, 2] = np.nan
    with pytest.raises(ActionError, match=r"world 3, uav_1: action\[2\] is nan"):
        env.step(actions)
    with pytest.raises(ActionError, match="expected shape"):
        env.step(np.zeros((N, 4)))


def test_gymnasium_vector_env_autoreset_next_step() -> None:
    env = UavVectorEnv(crash_scenario(), N, seed=SEED)
    assert env.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    obs, _ = env.reset(seed=SEED)
    assert obs.shape == (N, env.single_observation_space.shape[0])
    assert env.observation_space.contains(obs)
    ended = np.zeros(N, bool)
    crashes = 0
    for _ in range(20):
        obs, rewards, terminated, truncated, info = env.step(np.tile([0.0, 0.0, -1.0, 0.0], (N, 1)))
        # A world that ended last step is reset now: reward 0, no flags (Gymnasium's rule).
        assert np.all(rewards[ended] == 0) and not np.any(terminated[ended] | truncated[ended])
        assert np.all(info["reset"] == ended)
        ended = terminated | truncated
        crashes += int(np.sum(terminated))
        assert env.observation_space.contains(obs)
    # The learner (uav_0, 0.4 m up, always diving) crashes, which ends its world's episode.
    assert crashes > 0


def test_gymnasium_vector_env_drives_the_others_with_the_callable() -> None:
    seen = []

    def others(observations: np.ndarray) -> np.ndarray:
        seen.append(observations.shape)
        return np.full((*observations.shape[:-1], 4), 0.5)

    env = UavVectorEnv(crash_scenario(), 3, seed=SEED, other_actions=others, autoreset_mode="same_step")
    env.reset(seed=1)
    _, _, _, _, info = env.step(np.zeros((3, 4)))
    assert seen == [(3, 2, env.single_observation_space.shape[0])]
    assert "final_obs" in info and info["final_obs"].shape == (3, env.single_observation_space.shape[0])


@pytest.mark.slow
@pytest.mark.parametrize("bad", [{"scenario": "no_such_scenario"}, {"num_envs": 0}, {"other_actions": "telepathy"}])
def test_a_vector_env_whose_constructor_failed_closes_quietly(bad) -> None:
    """A constructor that raised part-way leaves an object that gymnasium still closes when it is
    collected: that close raises nothing (it used to print an ignored AttributeError)."""
    import gc
    import sys

    from uav_info_env import UavInfoError

    ignored = []
    previous, sys.unraisablehook = sys.unraisablehook, ignored.append
    try:
        try:
            UavVectorEnv(**{"scenario": "paper_heterogeneous", "num_envs": 2, **bad})
        except UavInfoError:
            pass
        else:
            raise AssertionError(f"{bad} was accepted")
        gc.collect()
    finally:
        sys.unraisablehook = previous
    assert [repr(u.exc_value) for u in ignored] == []
