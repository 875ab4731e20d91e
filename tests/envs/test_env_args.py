"""Every vector API takes ``parallel_env``'s arguments (``max_steps``/``max_cycles``,
``action_kind``, ``dynamics``, ``observation``, scenario overrides) and, given the same ones,
runs the same world: world 0 of each is checked against a ParallelEnv reset with the same seed and
stepped with the same actions (the reference), up to the step limit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import uav_info_env as uie
from uav_info_env import ParameterError
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv
from uav_info_env.train.sb3 import UavSb3VecEnv

SEED, WORLDS = 5, 2
# Every argument changes what world 0 does: velocity commands with kinematic dynamics fly
# otherwise than accelerations through the full model, and the limit ends the episode at 6.
ARGS = dict(
    max_cycles=6,
    action_kind="velocity",
    dynamics="kinematic",
    observation="dict",
    reward__collision_penalty=2.5,
)
ACTION = np.array([0.5, -0.25, 0.125, 0.75])  # exact in float32 and float64


def constant_actions(observations: np.ndarray) -> np.ndarray:
    return np.broadcast_to(ACTION, (*observations.shape[:-1], 4)).copy()


class BatchAdapter:
    def __init__(self) -> None:
        self.env = UavBatchEnv("paper_heterogeneous", WORLDS, seed=SEED, **ARGS)
        self.scenario = self.env.scenario

    def reset(self) -> dict:
        obs, _ = self.env.reset(SEED)
        return {k: v[0, 0] for k, v in obs.items()}

    def step(self) -> tuple[dict, bool]:
        actions = np.broadcast_to(ACTION, (WORLDS, self.env.num_agents, 4))
        obs, _, _, truncated, _ = self.env.step(actions)
        return {k: v[0, 0] for k, v in obs.items()}, bool(truncated[0, 0])


class GymVectorAdapter:
    def __init__(self, make_vec: bool) -> None:
        if make_vec:
            self.env = gym.make_vec(
                uie.ENV_ID, num_envs=WORLDS, vectorization_mode="vector_entry_point",
                scenario="paper_heterogeneous", other_policy=constant_actions, seed=SEED, **ARGS,
            )  # fmt: skip
            assert isinstance(self.env, UavVectorEnv)
        else:
            self.env = UavVectorEnv("paper_heterogeneous", WORLDS, seed=SEED, other_actions=constant_actions, **ARGS)
        self.scenario = self.env.env.scenario

    def reset(self) -> dict:
        obs, _ = self.env.reset(seed=SEED)
        assert self.env.observation_space.contains(obs)
        return {k: v[0] for k, v in obs.items()}

    def step(self) -> tuple[dict, bool]:
        obs, _, _, truncated, _ = self.env.step(np.tile(ACTION, (WORLDS, 1)))
        return {k: v[0] for k, v in obs.items()}, bool(truncated[0])


class Sb3Adapter:
    def __init__(self) -> None:
        self.env = UavSb3VecEnv("paper_heterogeneous", WORLDS, seed=SEED, **ARGS)
        self.scenario = self.env.env.scenario

    def reset(self) -> dict:
        self.env.seed(SEED)
        obs = self.env.reset()
        return {k: v[0] for k, v in obs.items()}

    def step(self) -> tuple[dict, bool]:
        obs, _, dones, infos = self.env.step(np.tile(ACTION, (self.env.num_envs, 1)))
        if dones[0]:
            assert infos[0]["TimeLimit.truncated"]
            return infos[0]["terminal_observation"], True
        return {k: v[0] for k, v in obs.items()}, False


class RllibAdapter:
    def __init__(self) -> None:
        pytest.importorskip("ray.rllib")
        from uav_info_env.train.rllib import UavVectorMultiAgentEnv

        config = {"scenario": "paper_heterogeneous", "seed": SEED, **ARGS}
        self.env = UavVectorMultiAgentEnv(config, num_envs=WORLDS)
        self.scenario = self.env.batch.scenario

    def reset(self) -> dict:
        obs, _ = self.env.reset(seed=SEED)
        return obs[0]["uav_0"]

    def step(self) -> tuple[dict, bool]:
        actions = [{a: ACTION for a in self.env.possible_agents}] * WORLDS
        obs, _, _, truncateds, _ = self.env.step(actions)
        return obs[0]["uav_0"], truncateds[0]["__all__"]


ADAPTERS = {
    "UavBatchEnv": BatchAdapter,
    "UavVectorEnv": lambda: GymVectorAdapter(make_vec=False),
    "gym.make_vec": lambda: GymVectorAdapter(make_vec=True),
    "UavSb3VecEnv": Sb3Adapter,
    "UavVectorMultiAgentEnv": RllibAdapter,
}


def assert_same_fields(actual: dict, expected: dict, what: str) -> None:
    assert set(actual) == set(expected), what
    for name, value in expected.items():
        np.testing.assert_array_equal(actual[name], value, err_msg=f"{what}: {name}")


@pytest.mark.parametrize("api", list(ADAPTERS))
def test_vector_api_runs_the_world_parallel_env_runs_with_the_same_arguments(api: str) -> None:
    reference = uie.parallel_env("paper_heterogeneous", **ARGS)
    adapter = ADAPTERS[api]()
    assert adapter.scenario == reference.scenario
    expected, _ = reference.reset(seed=SEED)
    assert_same_fields(adapter.reset(), expected["uav_0"], f"{api} reset")
    for step in range(1, 7):
        observations, _, _, truncations, _ = reference.step({a: ACTION.astype(np.float32) for a in reference.agents})
        actual, truncated = adapter.step()
        assert_same_fields(actual, observations["uav_0"], f"{api} step {step}")
        assert truncated == truncations["uav_0"] == (step == 6), f"{api} step {step}"


def test_make_vec_defaults_to_the_rust_vector_env_and_checks_its_arguments() -> None:
    env = gym.make_vec(uie.ENV_ID, num_envs=3, max_steps=4)
    assert isinstance(env, UavVectorEnv) and env.num_envs == 3
    assert env.env.scenario.max_steps == 4
    # Gymnasium's own vectorisation of the single env is still there.
    sync = gym.make_vec(uie.ENV_ID, num_envs=2, vectorization_mode="sync", max_steps=4)
    assert isinstance(sync, gym.vector.SyncVectorEnv)
    assert sync.single_observation_space == env.single_observation_space
    with pytest.raises(ParameterError, match="other_policy"):
        gym.make_vec(uie.ENV_ID, num_envs=2, other_policy="greedy")
    with pytest.raises(ParameterError, match="agent"):
        gym.make_vec(uie.ENV_ID, num_envs=2, agent="drone_1")
    with pytest.raises(ParameterError, match="max_cycles: is an alias"):
        UavBatchEnv("paper_single", 2, max_steps=3, max_cycles=4)
    with pytest.raises(ParameterError, match="observation"):
        UavSb3VecEnv("paper_single", 2, observation="image")


def test_tracked_velocity_follows_the_first_order_loop_in_every_front_end() -> None:
    """``action_kind="tracked_velocity"`` on the kinematic model with accel commands: each step
    applies ``(v_d - v) / 0.5 s`` for the whole 0.1 s period, so from hover the velocity after k
    steps is ``v_d (1 - 0.8**k)`` (v_d = action * max_speed 2 m/s); the command kind is kept."""
    action = np.array([0.25, -0.5, 0.0, 0.0])
    desired = 2.0 * action[:3]
    env = uie.parallel_env("paper_single", action_kind="tracked_velocity", dynamics="kinematic")
    env.reset(seed=0)
    assert env.scenario.to_dict()["uavs"][0]["command"] == "accel"
    batch = UavBatchEnv("paper_single", 1, seed=0, action_kind="tracked_velocity", dynamics="kinematic")
    batch.reset(0)
    np.testing.assert_array_equal(batch.batch.configurations()[0], env.world.configurations())
    for k in range(1, 11):
        env.step({agent: action for agent in env.agents})
        batch.step(action[None, None, :])
        expected = desired * (1.0 - 0.8**k)
        np.testing.assert_allclose(env.world.configuration_rates()[0, :3], expected, atol=1e-9)
        np.testing.assert_array_equal(batch.batch.configurations()[0], env.world.configurations())


def test_action_kinds_set_the_action_head_and_bad_pairs_name_the_field() -> None:
    tracked = uie.parallel_env("paper_single", action_kind="tracked_velocity")
    assert tracked.scenario.to_dict()["uavs"][0]["action"] == "tracked_velocity"
    # A command kind over a tracked_velocity scenario makes the action a command again.
    again = uie.parallel_env(tracked.scenario, action_kind="velocity")
    assert again.scenario.to_dict()["uavs"][0]["action"] == "command"
    uavs = tracked.scenario.to_dict()["uavs"]
    uavs[0]["command"] = "thrust_torque"
    with pytest.raises(uie.ScenarioError, match=r"uavs\[0\]\.action"):
        tracked.scenario.replace({"uavs": uavs})


def test_the_kinds_and_modes_are_the_engines():
    """Every engine command kind and dynamics mode is accepted (the names come from the engine),
    and ``tracked_velocity`` is the engine's action head."""
    from uav_info_env import _core
    from uav_info_env.envs.env_args import ACTION_KINDS, DYNAMICS_MODES, resolve_env_args

    assert set(_core.COMMAND_KINDS) == {"accel", "velocity", "waypoint", "thrust_torque"}
    assert ACTION_KINDS == (*_core.COMMAND_KINDS, "tracked_velocity")
    for dynamics in DYNAMICS_MODES:
        uavs = resolve_env_args("paper_single", dynamics=dynamics).scenario.to_dict()["uavs"]
        assert {u["dynamics"] for u in uavs} == {dynamics}
    for kind in _core.COMMAND_KINDS:
        uavs = resolve_env_args("paper_single", action_kind=kind).scenario.to_dict()["uavs"]
        assert {(u["command"], u["action"]) for u in uavs} == {(kind, "command")}
