"""A batched team policy against its independent reference: one single-world policy per world of
the batch, world ``i``'s episode ``k`` reset ``(episode_seed(seed, k), env_index=i)`` and its
team seeded ``apf_seed(world seed, i)``, across auto-resets (the batch's documented seeding)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from uav_info_env import World
from uav_info_env.envs.vector import episode_seed
from uav_info_env.policies.apf import apf_seed


def play_against_singles(
    env: Any, policy: Any, make_single: Callable[[World], Any], batch_seed: int, steps: int, label: str = ""
) -> tuple[list[int], bool]:
    """Resets ``env`` (a ``same_step`` auto-resetting batch) with ``batch_seed`` and plays
    ``steps`` batched decisions of ``policy``, asserting that every world's actions equal its
    single-world policy's (``make_single(world)``) at every step. Returns the episodes each world
    finished and whether any action was non-zero."""
    n = env.num_envs
    env.reset(seed=batch_seed)
    worlds = [World(env.scenario) for _ in range(n)]
    teams = [make_single(w) for w in worlds]
    episode = [0] * n

    def start(i: int) -> None:
        world_seed = episode_seed(batch_seed, episode[i])
        worlds[i].reset(world_seed, env_index=i)
        teams[i].reset(apf_seed(world_seed, i))

    for i in range(n):
        start(i)
    moved = False
    for step in range(steps):
        actions = policy.actions()
        for i in range(n):
            plan = teams[i].actions().astype(np.float64)
            np.testing.assert_allclose(actions[i], plan, rtol=0, atol=1e-6, err_msg=f"{label}world {i} step {step}")
            worlds[i].step(plan)
            if worlds[i].terminated or worlds[i].truncated:
                episode[i] += 1
                start(i)
        moved |= bool(np.any(actions != 0))
        env.step(actions.astype(np.float32))
    return episode, moved
