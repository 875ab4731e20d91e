"""Reference policies that act through the env's own action interface.

Each takes the env (a ParallelEnv from :func:`uav_info_env.parallel_env`, or a bare
``uav_info_env._core.World``), and ``policy(observations)`` returns ``{agent: action}`` for the
live agents, with actions in the agents' ``Box(-1, 1, (4,))`` for their command kind — the same
type a learned policy returns, so APF and PPO are compared on equal footing. ``policy.actions()``
gives all UAVs' actions as one ``(num_uavs, 4)`` float32 array (zeros for disabled UAVs).

- :class:`APFPolicy` — the paper's artificial-potential-field planner (Sec. III–IV): every UAV
  plans alone from the team's shared knowledge (decentralised), switching between gradient
  navigation, measuring and minimum escaping (PRM roadmap); gains in the scenario's
  ``[planner]`` table. Planning runs in Rust for all UAVs in one call.
- :class:`GreedyPolicy` — flies straight to the known target with the highest own information
  value (nearest among equals), no obstacle avoidance.
- :class:`RandomPolicy` — uniform random actions from the env's ``np_random``-seeded spaces.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core


class _WorldPolicy:
    def __init__(self, env: Any) -> None:
        self.env = env

    @property
    def world(self) -> _core.World:
        return getattr(self.env, "world", self.env)

    def _agents(self) -> list[str]:
        agents = getattr(self.env, "agents", None)
        if agents is not None:
            return list(agents)
        return [f"uav_{i}" for i, alive in enumerate(self.world.alive()) if alive]

    def _index(self, agent: str) -> int:
        index = getattr(self.env, "agent_index", None)
        return index(agent) if index is not None else int(agent.split("_")[1])

    def reset(self, seed: int | None = None) -> None:
        """Called at the start of an episode."""

    def actions(self) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, observations: Any = None) -> dict[str, np.ndarray]:
        actions = self.actions()
        return {agent: actions[self._index(agent)] for agent in self._agents()}


class APFPolicy(_WorldPolicy):
    """The paper's APF planner for every UAV of the env's world (see the module doc)."""

    def __init__(self, env: Any, seed: int = 0) -> None:
        super().__init__(env)
        self._team = _core.ApfTeam(self.world.num_uavs, seed)

    def reset(self, seed: int | None = None) -> None:
        self._team.reset(0 if seed is None else seed)

    def actions(self) -> np.ndarray:
        return self._team.act(self.world)

    @property
    def modes(self) -> dict[str, str]:
        """Each UAV's planner mode: gradient_navigation, measuring or minimum_escaping."""
        return {f"uav_{i}": mode for i, mode in enumerate(self._team.modes())}

    def roadmap(self, agent: str) -> dict[str, np.ndarray] | None:
        """The agent's last escape roadmap (subspace, milestones, potentials, edges, path)."""
        return self._team.roadmap(self._index(agent))

    def local_minima_detected(self, agent: str) -> int:
        """How many local minima the agent's planner detected this episode."""
        return self._team.local_minima_detected(self._index(agent))


class GreedyPolicy(_WorldPolicy):
    """Straight to the most valuable known target, nearest first among equals."""

    def actions(self) -> np.ndarray:
        return _core.greedy_actions(self.world)


class RandomPolicy(_WorldPolicy):
    """Uniform random actions in each agent's action space."""

    def __init__(self, env: Any, seed: int | None = None) -> None:
        super().__init__(env)
        self._rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        if seed is not None:
            self._rng = np.random.default_rng(seed)

    def actions(self) -> np.ndarray:
        return self._rng.uniform(-1.0, 1.0, size=(self.world.num_uavs, 4)).astype(np.float32)
