"""The paper's APF planner driving every UAV of every world of a :class:`~uav_info_env.vector.BatchEnv`
in one Rust call (``_core.BatchApf``: the worlds planned in parallel on the batch's threads, GIL
released).

World ``i``'s planners are reset whenever the world starts an episode (a reset or an auto-reset),
seeded ``apf_seed(episode_seed(seed, k), i)`` for its episode ``k``; ``apf_seed(s, 0) == s``, so
world 0 plans exactly as :class:`uav_info_env.APFPolicy` after ``env.reset(seed=s)``. The result
of a world therefore depends on (seed, i, k) only, never on N or the thread count.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from ._core import BatchApf, apf_seed

__all__ = ["BatchAPFPolicy", "apf_seed"]


class BatchAPFPolicy:
    """APF actions for all (world, UAV) pairs of ``env`` (a ``BatchEnv`` or a ``_core.BatchWorld``)."""

    def __init__(self, env: Any) -> None:
        self.batch = getattr(env, "batch", env)
        self._planners = BatchApf(self.batch)

    def actions(self) -> npt.NDArray[np.float64]:
        """(N, agents, 4) env actions for the worlds' current states (zeros for collided UAVs)."""
        return self._planners.act(self.batch)

    def __call__(self, observations: Any = None) -> npt.NDArray[np.float64]:
        """Same as :meth:`actions`; the planners read the worlds, not the observations."""
        return self.actions()

    def modes(self, world: int) -> list[str]:
        """Each UAV's planner mode in world ``world``."""
        return self._planners.modes(world)
