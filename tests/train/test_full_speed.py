"""results/analyses/full_speed.py: the rescaled actor keeps each UAV's direction and yaw rate,
flies at norm 1 above the threshold and leaves a hover alone."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "results" / "analyses"))

import full_speed  # noqa: E402


class Fixed:
    """An actor that always asks for the same actions."""

    def __init__(self, actions):
        self.actions = actions

    def reset(self, seeds):
        self.seeds = seeds

    def act(self, worlds, observations):
        return [dict(self.actions) for _ in worlds]


def test_velocity_is_rescaled_to_full_speed_above_the_threshold_only() -> None:
    actions = {"uav_0": [0.3, -0.4, 0.0, 0.5], "uav_1": [0.01, 0.02, 0.0, -0.2]}
    norms: list[float] = []
    actor = full_speed.FullSpeed(Fixed(actions), 0.05, norms)
    actor.reset([3])
    (out,) = actor.act([0], [{}])
    np.testing.assert_allclose(out["uav_0"], [0.6, -0.8, 0.0, 0.5], rtol=1e-6)
    np.testing.assert_allclose(out["uav_1"], actions["uav_1"], rtol=1e-6)
    np.testing.assert_allclose(norms, [0.5, np.hypot(0.01, 0.02)], rtol=1e-6)
    assert actor.actor.seeds == [3]
