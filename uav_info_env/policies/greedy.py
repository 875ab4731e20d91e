"""The naive greedy baseline: straight to the known target with the highest own information value
(nearest among equals), no obstacle avoidance (Rust: ``rust_core::policies::greedy``)."""

from __future__ import annotations

import numpy as np

from .. import _core
from .world_policy import _WorldPolicy

__all__ = ["GreedyPolicy"]


class GreedyPolicy(_WorldPolicy):
    """Straight to the most valuable known target, nearest first among equals."""

    def actions(self) -> np.ndarray:
        return _core.greedy_actions(self.world)
