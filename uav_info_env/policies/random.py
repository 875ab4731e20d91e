"""Uniform random actions: the floor of the leaderboard."""

from __future__ import annotations

from typing import Any

import numpy as np

from .world_policy import _WorldPolicy

__all__ = ["RandomPolicy"]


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
