"""The interface every single-world reference policy shares (see the package doc)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from ..agents import agent_index, agent_name


class _WorldPolicy:
    """The single-world policy interface: ``policy(observations)`` gives ``{agent: action}`` for the
    live agents, ``policy.actions()`` a ``(num_uavs, 4)`` array; ``env`` is a ParallelEnv or a bare
    ``World``."""

    def __init__(self, env: Any) -> None:
        self.env = env

    @property
    def world(self) -> _core.World:
        return getattr(self.env, "world", self.env)

    def _agents(self) -> list[str]:
        agents = getattr(self.env, "agents", None)
        if agents is not None:
            return list(agents)
        return [agent_name(i) for i, alive in enumerate(self.world.alive()) if alive]

    def _index(self, agent: str) -> int:
        index = getattr(self.env, "agent_index", None)
        return index(agent) if index is not None else agent_index(agent)

    def reset(self, seed: int | None = None) -> None:
        """Called at the start of an episode."""

    def actions(self) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, observations: Any = None) -> dict[str, np.ndarray]:
        actions = self.actions()
        return {agent: actions[self._index(agent)] for agent in self._agents()}
