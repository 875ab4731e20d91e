"""Ray RLlib (new API stack) over the Rust batch engine: one ``BatchWorld`` per env runner.

RLlib's ``MultiAgentEnvRunner`` vectorises multi-agent envs through a ``VectorMultiAgentEnv``:
per step it hands over one action dict per sub-env and expects lists of per-sub-env dicts back
(next-step auto-reset). Its own ``make_vec`` only builds ``SyncVectorMultiAgentEnv``, which
steps a Python list of envs one after another. [`UavVectorMultiAgentEnv`][uav_info_env.train.rllib.UavVectorMultiAgentEnv] implements the
same contract over *one* batch of worlds (one Rust call per step for all of a runner's worlds,
GIL released), and [`UavMultiAgentEnvRunner`][uav_info_env.train.rllib.UavMultiAgentEnvRunner] is the ``MultiAgentEnvRunner`` that builds it
instead (``config.env_runners(env_runner_cls=UavMultiAgentEnvRunner)``). The per-agent dicts
remain: they are the format of RLlib's ``MultiAgentEpisode``; what goes is the Python loop of
env objects and the copy of every world through a generic wrapper.

[`UavMultiAgentEnv`][uav_info_env.train.rllib.UavMultiAgentEnv] is one world as a plain ``MultiAgentEnv`` (``config.environment(
UavMultiAgentEnv, env_config=...)``): RLlib reads the spaces from it, and it also runs under
RLlib's default runner. Both read the same ``env_config``: ``scenario``, the options of
``parallel_env`` (``EnvOptions``: ``max_steps``/``max_cycles``, ``action_kind``, ``dynamics``,
``observation``; scenario overrides), plus ``seed`` (base seed, default 0: runner ``w`` uses ``seed + w`` when
RLlib's ``config.seed`` is unset) and ``threads`` (Rust threads per runner, default 1, as each
runner already has its own CPU).

Semantics per world are ``UavBatchEnv``'s (``next_step`` auto-reset): agents ``uav_0…``, a UAV
that collides is terminated and drops out of the dicts, ``__all__`` ends the episode when the
world terminates or is truncated at its step limit. Needs the ``rllib`` extra.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from ray.rllib.env.multi_agent_env import MultiAgentEnv
from ray.rllib.env.multi_agent_env_runner import MultiAgentEnvRunner
from ray.rllib.env.vector.vector_multi_agent_env import VectorMultiAgentEnv

from .._core import ParameterError, observation_layout
from ..agents import agent_name
from ..envs.env_args import resolve_env_args
from ..envs.vector import UavBatchEnv
from ..layout import Layout

__all__ = [
    "UavMultiAgentEnv",
    "UavMultiAgentEnvRunner",
    "UavVectorMultiAgentEnv",
    "sensor_groups",
]

_RUNNER_KEYS = ("seed", "threads")


def _env_kwargs(env_config: dict[str, Any] | None) -> dict[str, Any]:
    """``env_config`` without the runner's own keys: ``scenario``, the `EnvOptions` and
    scenario overrides."""
    kwargs = {k: v for k, v in dict(env_config or {}).items() if k not in _RUNNER_KEYS}
    kwargs.setdefault("scenario", "paper_heterogeneous")
    return kwargs


def sensor_groups(env_config: dict[str, Any] | None = None) -> dict[str, list[str]]:
    """The scenario's UAVs grouped by sensor model, in order of first appearance:
    ``{"sensor_0": ["uav_0", "uav_2"], "sensor_1": ["uav_1"], ...}`` (for one policy per
    sensor type)."""
    scenario = resolve_env_args(**_env_kwargs(env_config)).scenario
    groups: dict[str, list[str]] = {}
    keys: list[str] = []
    for j, uav in enumerate(scenario.to_dict()["uavs"]):
        key = repr(uav["sensor"])
        if key not in keys:
            keys.append(key)
        groups.setdefault(f"sensor_{keys.index(key)}", []).append(agent_name(j))
    return groups


class UavMultiAgentEnv(MultiAgentEnv):
    """One world of ``env_config`` as an RLlib ``MultiAgentEnv`` (see the module doc)."""

    def __init__(self, env_config: dict[str, Any] | None = None) -> None:
        super().__init__()
        self.env_config = dict(env_config or {})
        scenario, observation = resolve_env_args(**_env_kwargs(self.env_config))
        layout = Layout(observation_layout(scenario))
        space = layout.box() if observation == "flat" else layout.dict_space()
        self.possible_agents = [agent_name(j) for j in range(scenario.num_uavs)]
        self.agents = list(self.possible_agents)
        self.observation_spaces = {a: space for a in self.possible_agents}
        self.action_spaces = {a: gym.spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32) for a in self.possible_agents}
        self._worlds: UavVectorMultiAgentEnv | None = None  # built at the first reset

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._worlds is None:
            self._worlds = UavVectorMultiAgentEnv(self.env_config, num_envs=1)
        observations, infos = self._worlds.reset(seed=seed, options=options)
        self.agents = list(observations[0])
        return observations[0], infos[0]

    def step(self, action_dict: dict[str, Any]):  # type: ignore[override]  # RLlib types agent ids as Hashable
        if self._worlds is None:
            from .._core import StateError

            raise StateError("step(): call reset() before the first step")
        observations, rewards, terminateds, truncateds, infos = self._worlds.step([action_dict])
        self.agents = list(observations[0])
        return observations[0], rewards[0], terminateds[0], truncateds[0], infos[0]


class UavVectorMultiAgentEnv(VectorMultiAgentEnv):
    """``num_envs`` worlds of ``env_config`` in one Rust batch, with RLlib's vector multi-agent
    interface: ``reset`` returns lists of per-world observation and info dicts, ``step`` takes
    a list of per-world action dicts and returns lists of per-world dicts; a world whose
    episode ended is reset at its next step (its observations start the new episode, rewards 0).

    ``envs`` holds one ``UavMultiAgentEnv`` per world for RLlib's space look-ups only (the same
    unstepped object: the worlds live in `batch`).
    """

    def __init__(self, env_config: dict[str, Any] | None = None, num_envs: int = 1, seed: int | None = None) -> None:
        super().__init__()
        config = dict(env_config or {})
        threads = config.get("threads", 1)
        base_seed = config.get("seed", 0) if seed is None else seed
        if isinstance(base_seed, bool) or not isinstance(base_seed, (int, np.integer)):
            raise ParameterError(f"seed: expected an integer, got {base_seed!r}")
        self.batch = UavBatchEnv(
            num_envs=num_envs,
            seed=int(base_seed),
            autoreset_mode="next_step",
            threads=threads,
            **_env_kwargs(config),
        )
        spaces_env = UavMultiAgentEnv(config)
        self.envs = [spaces_env] * num_envs
        self.num_envs = num_envs
        self.possible_agents = spaces_env.possible_agents
        self._index = {a: j for j, a in enumerate(self.possible_agents)}
        # RLlib types these with str keys, MultiAgentEnv's with Hashable ones: the same dicts.
        self.single_observation_spaces = spaces_env.observation_spaces  # type: ignore[assignment]
        self.single_action_spaces = spaces_env.action_spaces  # type: ignore[assignment]
        # RLlib reads these for its connectors' input spaces: the agents' spaces as Dicts.
        self.single_observation_space = gym.spaces.Dict(self.single_observation_spaces)
        self.single_action_space = gym.spaces.Dict(self.single_action_spaces)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.metadata = {"autoreset_mode": "next_step"}
        self._actions = np.zeros((num_envs, len(self.possible_agents), 4))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Every world's next episode (``seed``: episode 0 of every world from that seed)."""
        if isinstance(seed, (list, tuple)):
            seed = seed[0]  # world i runs on stream i of one seed: one seed seeds them all
        self.batch.reset(seed)
        observations = self._observation_copy()
        return (
            [self._all_agents(observations, i) for i in range(self.num_envs)],
            [{} for _ in range(self.num_envs)],
        )

    def step(self, actions: list[dict[str, Any]]):  # type: ignore[override]  # RLlib's ArrayType
        if len(actions) != self.num_envs:
            raise ParameterError(f"actions: expected {self.num_envs} dicts (one per world), got {len(actions)}")
        self._actions.fill(0.0)
        for i, world_actions in enumerate(actions):
            for agent, action in world_actions.items():
                self._actions[i, self._index[agent]] = action
        _, rewards, terminated, truncated, info = self.batch.step(self._actions)
        observations = self._observation_copy()
        active, reset, over = info["active"], info["reset"], info["episode_over"]
        world_truncated = self.batch.batch.truncated
        out: tuple[list[Any], ...] = ([], [], [], [], [])
        for i in range(self.num_envs):
            if reset[i]:
                # The new episode's first step: RLlib starts a new MultiAgentEpisode from it.
                obs, rew = self._all_agents(observations, i), dict.fromkeys(self.possible_agents, 0.0)
                term = dict.fromkeys(self.possible_agents, False)
                trunc = dict(term)
                term["__all__"] = trunc["__all__"] = False
            else:
                acting = np.flatnonzero(active[i])
                names = [str(self.possible_agents[j]) for j in acting]
                obs = {a: self._shaped(observations[i, j]) for a, j in zip(names, acting)}
                rew = {a: float(rewards[i, j]) for a, j in zip(names, acting)}
                term = {a: bool(terminated[i, j]) for a, j in zip(names, acting)}
                trunc = {a: bool(truncated[i, j]) for a, j in zip(names, acting)}
                term["__all__"] = bool(over[i] and not world_truncated[i])
                trunc["__all__"] = bool(over[i] and world_truncated[i])
            for column, value in zip(out, (obs, rew, term, trunc, {})):
                column.append(value)
        return out

    def _observation_copy(self) -> Any:
        # One copy per step: the batch overwrites its buffer at the next step, the episodes
        # keep what they are given.
        return self.batch.batch.observations.copy()

    def _all_agents(self, observations: np.ndarray, i: int) -> dict[str, Any]:
        return {str(a): self._shaped(observations[i, j]) for j, a in enumerate(self.possible_agents)}

    def _shaped(self, flat: np.ndarray) -> Any:
        return self.batch.in_observation_mode(flat)

    def close_extras(self, **kwargs: Any) -> None:
        # Also called (by VectorMultiAgentEnv.__del__) on an object whose constructor raised
        # before the batch existed: nothing to close then.
        batch = self.__dict__.get("batch")
        if batch is not None:
            batch.close()


class UavMultiAgentEnvRunner(MultiAgentEnvRunner):
    """RLlib's ``MultiAgentEnvRunner`` hosting its ``num_envs_per_env_runner`` worlds in one
    [`UavVectorMultiAgentEnv`][uav_info_env.train.rllib.UavVectorMultiAgentEnv] (built from ``config.env_config``) instead of RLlib's
    Python list of envs. Everything else (connectors, episodes, metrics) is RLlib's."""

    def make_env(self) -> None:
        if self.env is not None:
            self.env.close()
        config = dict(self.config.env_config)
        seed = config.get("seed", 0) + (self.worker_index or 0)
        self.env = UavVectorMultiAgentEnv(config, num_envs=self.config.num_envs_per_env_runner, seed=seed)
        self.num_envs = self.env.num_envs
        self._needs_initial_reset = True
