"""What the team policies share: the grid-planning baselines' one team object per world
(``_core.GridBaselineTeam``, Rust: ``rust_core::policies::grid``), on the same interface as
[`APFPolicy`][uav_info_env.policies.apf.APFPolicy], and every batched team policy's one object per
batch (``_core.BatchTeams`` of the given ``kind``, the APF's included).

The batched forms act for every world of a [`UavBatchEnv`][uav_info_env.envs.vector.UavBatchEnv] in one
call (the worlds in parallel, world ``i``'s team seeded ``apf_seed(episode_seed(seed, k), i)`` in
its episode ``k``, so world ``i`` acts as the single-world policy after ``reset(seed)`` with its
seed).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from ..agents import agent_name
from .world_policy import _WorldPolicy


class _GridBaselinePolicy(_WorldPolicy):
    kind = ""

    def __init__(self, env: Any, seed: int = 0, params: dict[str, Any] | None = None) -> None:
        super().__init__(env)
        self._team = _core.GridBaselineTeam(self.kind, self.world.num_uavs, seed, params)

    def reset(self, seed: int | None = None) -> None:
        self._team.reset(0 if seed is None else seed)

    def actions(self) -> np.ndarray:
        return self._team.act(self.world)

    @property
    def goals(self) -> dict[str, int | None]:
        """Each UAV's current goal target index (None: nothing worth flying to)."""
        return {agent_name(i): goal for i, goal in enumerate(self._team.goals())}


class _BatchTeamPolicy:
    kind = ""

    def __init__(self, env: Any, params: dict[str, Any] | None = None) -> None:
        self.batch = getattr(env, "batch", env)
        self._teams = _core.BatchTeams(self.kind, self.batch, params)

    def actions(self) -> npt.NDArray[np.float64]:
        """(N, agents, 4) env actions for the worlds' current states (zeros for collided UAVs)."""
        return self._teams.act(self.batch)

    def __call__(self, observations: Any = None) -> npt.NDArray[np.float64]:
        """Same as `actions`; the teams read the worlds, not the observations."""
        return self.actions()
