"""``render_mode="human"``: frames shown in a matplotlib window, or one clear warning when there
is no display to show them on."""

from __future__ import annotations

import os
import sys
import warnings
from typing import Any

import numpy as np

from ..optional import require

# matplotlib's backends that draw to files or buffers only.
NON_INTERACTIVE_BACKENDS = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}


class HeadlessRenderWarning(UserWarning):
    """``render_mode="human"`` has no display to show frames on."""


def missing_display() -> str | None:
    """Why no window can be shown here (``None`` when one can)."""
    plt = require("matplotlib.pyplot", "render_mode='human'")
    backend = str(plt.get_backend()).lower()
    if backend.removeprefix("module://") in NON_INTERACTIVE_BACKENDS:
        return f"matplotlib's backend is the non-interactive {backend!r}"
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "neither DISPLAY nor WAYLAND_DISPLAY is set"
    return None


class HumanWindow:
    """One matplotlib figure whose image is updated with every frame. Without a display it
    warns once (when created) and then does nothing."""

    def __init__(self) -> None:
        self._plt = require("matplotlib.pyplot", "render_mode='human'")
        self._figure: Any = None
        self._image: Any = None
        reason = missing_display()
        self.headless = reason is not None
        if self.headless:
            warnings.warn(
                f"render_mode='human' shows nothing here: {reason}. Run with a display (a desktop "
                "session, or ssh -X), or make the env with render_mode='rgb_array' and write the "
                "episode to a file: uav_info_env.record_episode(env, policy, 'episode.mp4') (or "
                "'.gif', or '.html' for the interactive 3-D replay).",
                HeadlessRenderWarning,
                stacklevel=4,
            )

    def show(self, frame: np.ndarray) -> None:
        if self.headless:
            return
        plt = self._plt
        if self._figure is None or not plt.fignum_exists(self._figure.number):
            self._figure, axes = plt.subplots(figsize=(frame.shape[1] / 100, frame.shape[0] / 100))
            axes.set_axis_off()
            self._image = axes.imshow(frame)
            self._figure.tight_layout(pad=0)
            plt.show(block=False)
        else:
            self._image.set_data(frame)
        self._figure.canvas.draw_idle()
        self._figure.canvas.flush_events()

    def close(self) -> None:
        if self._figure is not None:
            self._plt.close(self._figure)
            self._figure = None
