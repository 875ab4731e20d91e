"""The Gymnasium single-agent env ``uav_info_env/InfoSearch-v0``: one learning UAV of a scenario;
the scenario's other UAVs are flown by ``other_policy`` (default: the APF planner).

    env = gymnasium.make("uav_info_env/InfoSearch-v0", scenario="paper_heterogeneous",
                         agent="uav_0", other_policy="apf")

Observation, action, reward and per-step info are the learning agent's entries of the
underlying [`UavParallelEnv`][uav_info_env.envs.parallel.UavParallelEnv] (``env.unwrapped.parallel``).

``gymnasium.make_vec(ENV_ID, num_envs=N)`` (``vectorization_mode`` ``None`` or
``"vector_entry_point"``) returns the Rust-backed [`UavVectorEnv`][uav_info_env.envs.vector.UavVectorEnv]
([`make_vector_env`][uav_info_env.envs.gym_env.make_vector_env]): N worlds in one batch, the other UAVs flown by the batched APF planner;
``"sync"``/``"async"`` still give Gymnasium's wrappers of N copies of this env.
``terminated`` when the learner's UAV collides or the episode terminates; ``truncated`` at the step
limit. Other UAVs that collide simply stop flying.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from .._core import ParameterError, StateError
from ..agents import agent_index, agent_name
from ..deprecation import renamed
from .env_args import EnvOptions, check_seed, with_env_options
from .parallel import ScenarioLike, UavParallelEnv

ENV_ID = "uav_info_env/InfoSearch-v0"
POLICY_NAMES = ("apf", "greedy", "random")

OtherPolicy = str | Callable[[dict[str, Any]], dict[str, Any]] | None


class UavEnv(gym.Env):
    """One learning UAV (``agent``) among the scenario's UAVs.

    Args:
        scenario: as for `uav_info_env.parallel_env`.
        agent: the learning agent, ``"uav_0"`` by default.
        other_policy: drives the other UAVs. ``None`` or ``"apf"`` (the APF planner,
            `uav_info_env.APFPolicy`), ``"greedy"``, ``"random"``, or a callable mapping the
            ParallelEnv's observations dict to an actions dict for the other live agents (its
            ``reset(seed=...)`` is called at every reset if it has one; it may read the world
            through ``env.unwrapped.parallel.world``). Actions it returns for the learner are
            ignored.
        **env_options: the `EnvOptions` (``render_mode``, ``max_steps``/``max_cycles``,
            ``action_kind``, ``dynamics``, ``observation``) and scenario overrides, as for
            `uav_info_env.parallel_env`.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    @with_env_options
    def __init__(
        self,
        scenario: ScenarioLike = "paper_heterogeneous",
        agent: str = "uav_0",
        other_policy: OtherPolicy = None,
        **env_options: Any,
    ) -> None:
        EnvOptions.from_kwargs(env_options, type(self))  # a stray keyword is named as this env's
        # The learner's collision ends its episode.
        self.parallel = UavParallelEnv(scenario, dead_uavs="remove", **env_options)
        if agent not in self.parallel.possible_agents:
            raise ParameterError(
                f"agent: {agent!r} is not an agent of the scenario; agents are {self.parallel.possible_agents}"
            )
        self.agent = agent
        if other_policy in (None, "apf", "greedy"):
            # Both planners fly accel, velocity or waypoint commands: refused now, not at every step.
            uavs = self.parallel.scenario.to_dict()["uavs"]
            teammates = [u for i, u in enumerate(uavs) if agent_name(i) != agent]
            if any(u.get("command") == "thrust_torque" for u in teammates):
                raise ParameterError(
                    f"other_policy: {other_policy or 'apf'!r} cannot fly thrust_torque teammates "
                    "(action_kind='thrust_torque'); pass other_policy='random' or a callable"
                )
        self.render_mode = self.parallel.render_mode
        self.metadata = {
            "render_modes": list(self.parallel.metadata["render_modes"]),
            "render_fps": self.parallel.metadata["render_fps"],
        }
        self.observation_space = self.parallel.observation_space(agent)
        self.action_space = self.parallel.action_space(agent)
        self._others = [a for a in self.parallel.possible_agents if a != agent]
        self._other_policy_spec = other_policy
        self._other_policy: Callable[[dict[str, Any]], dict[str, Any]] | None = None
        self._last_observation: Any = None
        self._done = True
        self._started = False

    @property
    def world(self):
        return self.parallel.world

    def metrics(self) -> dict[str, Any]:
        return self.parallel.metrics()

    def _make_other_policy(self) -> Callable[[dict[str, Any]], dict[str, Any]] | None:
        spec = self._other_policy_spec
        if not self._others:
            return None
        if spec is None or isinstance(spec, str):
            name = spec or "apf"
            if name not in POLICY_NAMES:
                raise ParameterError(f"other_policy: expected one of {POLICY_NAMES} or a callable, got {name!r}")
            try:
                from .. import policies  # imported lazily: the planner is only needed here
            except ImportError as exc:
                raise ParameterError(
                    f"other_policy: {name!r} needs uav_info_env.policies, which failed to import "
                    f"({exc}); pass a callable instead"
                ) from exc

            cls = {"apf": "APFPolicy", "greedy": "GreedyPolicy", "random": "RandomPolicy"}[name]
            return getattr(policies, cls)(self.parallel)
        if not callable(spec):
            raise ParameterError(f"other_policy: expected a name or a callable, got {type(spec).__name__}")
        return spec

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=check_seed(seed))
        if self._other_policy is None:
            self._other_policy = self._make_other_policy()
        # The inner env's seed comes from this env's generator, so reset(seed=s) fixes the episode.
        inner_seed = int(self.np_random.integers(0, 2**63 - 1))
        observations, infos = self.parallel.reset(seed=inner_seed, options=options)
        reset_policy = getattr(self._other_policy, "reset", None)
        if reset_policy is not None:
            reset_policy(seed=inner_seed)
        self._observations = observations
        self._last_observation = observations[self.agent]
        self._reset_info = infos[self.agent]
        self._done = False
        self._started = True
        return self._last_observation, self._reset_info

    def step(self, action):
        if not self._started:
            raise StateError("step(): call reset() before the first step")
        if self._done:
            raise StateError("step(): the episode has ended; call reset()")
        parallel = self.parallel
        # The learner's action is checked before the teammates plan (a planner that has planned
        # has moved on): a refused step changes nothing.
        actions = {self.agent: parallel.check_action(self.agent, action)}
        if not parallel.agents:
            # Over from its reset (nothing to learn): this step ends the episode, reward 0.
            self._done = True
            world = parallel.world
            return self._last_observation, 0.0, world.terminated, world.truncated, self._reset_info
        live_others = [a for a in parallel.agents if a != self.agent]
        if live_others:
            planned = self._other_policy(self._observations) if self._other_policy else {}
            for other in live_others:
                actions[other] = planned[other] if other in planned else np.zeros(4, np.float32)
        observations, rewards, terminations, truncations, infos = parallel.step(actions)
        self._observations = observations
        self._last_observation = observations[self.agent]
        terminated = bool(terminations[self.agent])
        truncated = bool(truncations[self.agent])
        self._done = terminated or truncated
        return self._last_observation, rewards[self.agent], terminated, truncated, infos[self.agent]

    def render(self):
        return self.parallel.render()

    def close(self) -> None:
        self.parallel.close()


@with_env_options
def make_vector_env(
    num_envs: int = 8,
    scenario: ScenarioLike = "paper_heterogeneous",
    agent: str = "uav_0",
    other_policy: str | Callable[..., Any] | None = None,
    **kwargs: Any,
):
    """``InfoSearch-v0``'s ``vector_entry_point``: a [`UavVectorEnv`][uav_info_env.envs.vector.UavVectorEnv] of
    ``num_envs`` worlds with the single env's arguments (``render_mode``: ``None`` or
    ``"rgb_array"``). ``other_policy``: ``None``/``"apf"``
    (the batched APF planner), ``"hold_still"``, or a batched callable (flat observations
    ``(N, r-1, size)`` to actions ``(N, r-1, 4)``); ``"greedy"`` and ``"random"`` have no batched
    form. Further keyword arguments (``seed``, ``threads``, ``autoreset_mode``, the `EnvOptions`
    and scenario overrides) go to ``UavVectorEnv``."""
    from .vector import UavVectorEnv

    if isinstance(other_policy, str) and other_policy not in ("apf", "hold_still"):
        raise ParameterError(
            f"other_policy: the vector env has 'apf', 'hold_still' or a batched callable, got {other_policy!r}"
        )
    return UavVectorEnv(scenario, num_envs, learner=agent_index(agent), other_actions=other_policy or "apf", **kwargs)


__getattr__ = renamed(__name__, globals(), {"InfoSearchEnv": "UavEnv"})


def register() -> None:
    """Registers ``uav_info_env/InfoSearch-v0`` with Gymnasium (done on ``import uav_info_env``)."""
    if ENV_ID not in gym.registry:
        gym.register(
            id=ENV_ID,
            entry_point="uav_info_env.envs.gym_env:UavEnv",
            vector_entry_point="uav_info_env.envs.gym_env:make_vector_env",
        )
