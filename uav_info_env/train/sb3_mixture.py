"""One SB3 ``VecEnv`` over several scenarios at once: a training distribution for the generalist
policy (``uav_info_env.train.nets``). Needs the ``train`` extra.

Each part is a [`UavSb3VecEnv`][uav_info_env.train.sb3.UavSb3VecEnv] (``num_worlds`` worlds of one scenario,
its own batch engine); the parts' sub-envs are concatenated in order. SB3 needs one observation
shape, so every part observes with the same slot counts: ``target_slots`` = the largest target
count of the parts (extra slots masked), the obstacle and UAV slots of the scenarios (they must
agree), and with ``critic_state`` the state slots padded to the largest counts.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from .._core import Scenario
from ..errors import ParameterError
from ..scenario import load_scenario
from .entity_layout import EntityLayout
from .sb3 import OneObjectVecEnv, UavSb3VecEnv

__all__ = ["MixtureVecEnv"]


def _counts(scenario: Scenario) -> dict[str, int]:
    spec = scenario.to_dict()
    return {"uavs": len(spec["uavs"]), "targets": len(spec["targets"]), "obstacles": len(spec.get("obstacles", []))}


class MixtureVecEnv(OneObjectVecEnv):
    """``parts``: ``(scenario, num_worlds)`` pairs (scenario: built-in name, TOML path or
    `Scenario`); part ``p`` seeds its worlds with ``seed + p``. Other keyword arguments
    (``threads``, ``critic_state``, scenario overrides such as ``max_steps``) go to every part."""

    render_mode = None

    def __init__(
        self,
        parts: Sequence[tuple[str | os.PathLike[str] | Scenario, int]],
        *,
        seed: int = 0,
        critic_state: bool = False,
        **kwargs: Any,
    ) -> None:
        if not parts:
            raise ParameterError("parts: at least one (scenario, num_worlds) pair")
        overrides = {k: v for k, v in kwargs.items() if k not in ("threads",)}
        scenarios = [load_scenario(s, **overrides) for s, _ in parts]
        counts = [_counts(s) for s in scenarios]
        target_slots = max(c["targets"] for c in counts)
        largest = {kind: max(c[kind] for c in counts) for kind in ("uavs", "targets", "obstacles")}
        self.parts = [
            UavSb3VecEnv(
                scenario, num_worlds, seed=seed + p, critic_state=critic_state,
                state_counts=largest if critic_state else None, threads=kwargs.get("threads", 0),
                observation__target_slots=target_slots,
            )
            for p, (scenario, (_, num_worlds)) in enumerate(zip(scenarios, parts))
        ]  # fmt: skip
        layouts = {EntityLayout.of_observation(env.env.scenario) for env in self.parts}
        if len(layouts) != 1:
            raise ParameterError(
                "parts: the scenarios' observation layouts differ in obstacle or UAV slots "
                f"({sorted(str(layout) for layout in layouts)}); give them the same [observation] slots"
            )
        self.layout = layouts.pop()
        if critic_state:
            self.state_layout = self.parts[0].state_layout
        self._bounds = np.cumsum([0] + [env.num_envs for env in self.parts])
        first = self.parts[0]
        super().__init__(int(self._bounds[-1]), first.observation_space, first.action_space)

    def _concat(self, values: list[Any]) -> Any:
        if isinstance(values[0], dict):
            return {key: np.concatenate([v[key] for v in values]) for key in values[0]}
        return np.concatenate(values)

    def reset(self) -> Any:
        return self._concat([env.reset() for env in self.parts])

    def step_async(self, actions: npt.NDArray[Any]) -> None:
        for env, start, stop in zip(self.parts, self._bounds[:-1], self._bounds[1:]):
            env.step_async(actions[start:stop])

    def step_wait(self) -> tuple[Any, npt.NDArray[np.float32], npt.NDArray[np.bool_], list[dict[str, Any]]]:
        results = [env.step_wait() for env in self.parts]
        infos = [info for r in results for info in r[3]]
        return (
            self._concat([r[0] for r in results]),
            np.concatenate([r[1] for r in results]),
            np.concatenate([r[2] for r in results]),
            infos,
        )

    def close(self) -> None:
        for env in self.parts:
            env.close()

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        seeds: list[int | None] = []
        for p, env in enumerate(self.parts):
            seeds += env.seed(None if seed is None else seed + p)
        return seeds
