"""``record_episode``: play one episode with a policy and write it; the suffix picks the output:
``.gif`` / ``.mp4`` (top-down video), ``.html`` (interactive 3-D replay), ``.npz`` (the
recording itself, replayable later with `uav_info_env.replay`)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import ParameterError, ParameterTypeError
from ..optional import require
from .episode_recording import EpisodeRecorder
from .top_down import render_top_down_image
from .video import VIDEO_SUFFIXES, VideoWriter

OUTPUT_SUFFIXES = (*VIDEO_SUFFIXES, ".html", ".npz")


def record_episode(
    env: Any,
    policy: Callable[[dict[str, Any]], dict[str, Any]],
    path: str | os.PathLike[str],
    max_steps: int | None = None,
    seed: int | None = None,
) -> Path:
    """Plays one episode of the ParallelEnv ``env`` with ``policy`` (``observations -> actions``;
    its ``reset(seed=...)`` is called first if it has one) and writes it to ``path``, whatever
    ``env.render_mode`` is: ``.gif`` or ``.mp4`` (one top-down frame after the reset and one per
    step), ``.html`` (the 3-D replay, one animation frame per step and the reset's) or ``.npz``
    (the recording). Stops after ``max_steps`` steps if given. Returns the path written."""
    parallel = getattr(env, "unwrapped", env)
    if not hasattr(parallel, "render_frame"):
        raise ParameterTypeError(f"env: expected a uav_info_env ParallelEnv, got {type(env).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in OUTPUT_SUFFIXES:
        raise ParameterError(f"path: expected a name ending in {', '.join(OUTPUT_SUFFIXES)}, got {path.name!r}")
    if path.is_dir():
        raise ParameterError(f"path: {str(path)!r} is a folder; expected a file to write")
    if suffix == ".html":
        require("plotly.graph_objects", "the 3-D replay")  # fail before playing, not after
    video = VideoWriter(path, fps=parallel.metadata["render_fps"]) if suffix in VIDEO_SUFFIXES else None
    recorder = None if video else EpisodeRecorder(parallel, policy, seed)
    # Paths are only accumulated when something will draw them.
    parallel._track_paths = True
    observations, _ = parallel.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset(seed=seed)

    def capture() -> None:
        if video:
            video.append(render_top_down_image(parallel.scene()))
        elif recorder is not None:
            recorder.capture()

    capture()
    steps = 0
    while parallel.agents and (max_steps is None or steps < max_steps):
        observations, *_ = parallel.step(policy(observations))
        capture()
        steps += 1
    if video:
        return video.close()
    assert recorder is not None  # no video: a recording
    recording = recorder.recording()
    if suffix == ".npz":
        return recording.save(path)
    from .replay3d import write_replay_html

    return write_replay_html(recording, path, fps=parallel.metadata["render_fps"])
