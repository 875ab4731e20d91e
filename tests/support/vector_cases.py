"""Episodes the vector and training tests share: a scenario where episodes end both ways, and
actions that crash some UAVs."""

from __future__ import annotations

import numpy as np

from uav_info_env import Scenario, generate_scenario


def crash_scenario(dynamics: str = "kinematic") -> Scenario:
    """Three UAVs, episodes truncated at 8 steps, uav_0 0.4 m above the ground (a downward push
    crashes it): episodes end both ways and collided agents occur."""
    base = generate_scenario(
        num_uavs=3,
        num_targets=4,
        num_static_obstacles=4,
        num_moving_obstacles=1,
        workspace_size=(40.0, 40.0, 20.0),
        seed=3,
    ).to_dict()
    base["max_steps"] = 8
    for uav in base["uavs"]:
        uav["dynamics"] = dynamics
    base["uavs"][0]["position"][2] = 0.4
    return Scenario.from_toml("", overrides=base)


def scripted_actions(step: int, n: int, r: int) -> np.ndarray:
    rng = np.random.default_rng(100 + step)
    actions = rng.uniform(-1.0, 1.0, size=(n, r, 4))
    actions[::2, 0, 2] = -1.0  # uav_0 of even worlds dives
    return actions
