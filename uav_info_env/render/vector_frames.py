"""Top-down frames of every world of a ``_core.BatchWorld``, drawn from its global ``state()``
(one state read for the batch, one drawing per world): what ``render()`` returns on the vector
envs made with ``render_mode="rgb_array"``."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import state_layout
from ..layout import Layout
from .scene import SceneStatics, scene_from_state
from .top_down import render_top_down


class BatchFrames:
    """``frames(batch)``: one ``size`` x ``size`` x 3 uint8 frame per world of ``batch`` (of
    ``scenario``), captioned with the world's index and step."""

    def __init__(self, scenario: Any, size: int = 320) -> None:
        self.statics = SceneStatics.from_scenario(scenario)
        self.layout = Layout(state_layout(scenario))
        self.size = int(size)

    def __call__(self, batch: Any) -> list[np.ndarray]:
        states, steps = batch.state(), batch.steps()
        return [
            render_top_down(
                scene_from_state(self.statics, self.layout, state, caption=f"world {w}, step {steps[w]}"),
                self.size,
                self.size,
            )
            for w, state in enumerate(states)
        ]
