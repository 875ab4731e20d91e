"""A small world of the grid-planning baselines' tests (three UAVs, six targets among obstacles)
and a single-world policy's actions over an episode of it."""

from __future__ import annotations

import numpy as np

from uav_info_env import World, generate_scenario, load_scenario


def small_world(max_steps: int = 200):
    """Three UAVs, six targets among six fixed obstacles and a moving one on a 40 m square."""
    generated = generate_scenario(
        num_uavs=3,
        num_targets=6,
        num_static_obstacles=6,
        num_moving_obstacles=1,
        workspace_size=(40.0, 40.0, 20.0),
        seed=11,
    )
    return load_scenario(generated, max_steps=max_steps)


def actions_of(make_policy, seed: int, steps: int = 200) -> np.ndarray:
    world = World(small_world())
    world.reset(seed)
    policy = make_policy(world)
    policy.reset(seed)
    played = []
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        a = policy.actions()
        played.append(np.array(a))
        world.step(a)
    return np.array(played)
