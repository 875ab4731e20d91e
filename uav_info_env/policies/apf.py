"""The paper's APF planner (Sec. III–IV; Rust: ``rust_core::policies::ApfTeam``), single and batched.

- [`APFPolicy`][uav_info_env.policies.apf.APFPolicy] — every UAV of one world plans alone from the team's shared knowledge
  (decentralised), switching between gradient navigation, measuring and minimum escaping (PRM
  roadmap); gains in the scenario's ``[planner]`` table. All UAVs are planned in one Rust call.
- [`BatchAPFPolicy`][uav_info_env.policies.apf.BatchAPFPolicy] — every UAV of every world of a [`UavBatchEnv`][uav_info_env.envs.vector.UavBatchEnv]
  in one Rust call (``_core.BatchTeams("apf", ...)``, the batching of the grid baselines: the
  worlds planned in parallel on the batch's threads, GIL released, Ctrl-C leaving every team as
  it was).

World ``i``'s batched planners are reset whenever the world starts an episode (a reset or an
auto-reset), seeded ``apf_seed(episode_seed(seed, k), i)`` for its episode ``k``; ``apf_seed(s, 0)
== s``, so world 0 plans exactly as [`APFPolicy`][uav_info_env.policies.apf.APFPolicy] after ``env.reset(seed=s)``. The result of
a world therefore depends on (seed, i, k) only, never on N or the thread count.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import ApfTeam, apf_seed, planner_presets
from ..agents import agent_name
from .grid import _BatchTeamPolicy
from .world_policy import _WorldPolicy

__all__ = ["APF_SETTINGS", "APFPolicy", "BatchAPFPolicy", "apf_seed"]


def _settings() -> dict[str, dict[str, Any]]:
    presets = planner_presets()
    paper, plus = presets["apf_paper"], presets["apf_plus"]
    differ = [key for key in paper if paper[key] != plus[key]]
    return {name: {key: preset[key] for key in differ} for name, preset in presets.items()}


#: The planner's two named settings (the engine's ``PlannerParams::paper`` and
#: ``PlannerParams::plus``), as the scenario ``[planner]`` fields in which they differ:
#: ``apf_paper`` is eqs. (8)-(12) and Sec. IV as written plus Sec. V-A's rule (a target measured by
#: a sensor model is worth nothing to every UAV carrying it), with no value thresholds;
#: ``apf_plus`` is the planner's defaults, with the project's extensions (value thresholds that
#: leave low values to a teammate and keep them out of escapes, and per-UAV zeroing). Pass one as
#: ``planner=`` overrides to an env: the scenario's other gains stay as they are.
APF_SETTINGS: dict[str, dict[str, Any]] = _settings()


class APFPolicy(_WorldPolicy):
    """The paper's APF planner for every UAV of the env's world (see the package doc)."""

    def __init__(self, env: Any, seed: int = 0) -> None:
        super().__init__(env)
        self._team = ApfTeam(self.world.num_uavs, seed)

    def reset(self, seed: int | None = None) -> None:
        self._team.reset(0 if seed is None else seed)

    def actions(self) -> np.ndarray:
        return self._team.act(self.world)

    @property
    def modes(self) -> dict[str, str]:
        """Each UAV's planner mode: gradient_navigation, measuring or minimum_escaping."""
        return {agent_name(i): mode for i, mode in enumerate(self._team.modes())}

    def roadmap(self, agent: str) -> dict[str, np.ndarray] | None:
        """The agent's last escape roadmap (subspace, milestones, potentials, edges, path)."""
        return self._team.roadmap(self._index(agent))

    def local_minima_detected(self, agent: str) -> int:
        """How many local minima the agent's planner detected this episode."""
        return self._team.local_minima_detected(self._index(agent))


class BatchAPFPolicy(_BatchTeamPolicy):
    """APF actions for all (world, UAV) pairs of ``env`` (a ``UavBatchEnv`` or a ``_core.BatchWorld``)."""

    kind = "apf"

    def modes(self, world: int) -> list[str]:
        """Each UAV's planner mode in world ``world``."""
        return self._teams.modes(world)
