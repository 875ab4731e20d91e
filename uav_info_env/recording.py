"""``record_episode``: play one episode with a policy and write it as an animated GIF."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable

from .rendering import save_animation


def record_episode(
    env: Any,
    policy: Callable[[dict[str, Any]], dict[str, Any]],
    path: str | os.PathLike[str],
    max_steps: int | None = None,
    seed: int | None = None,
) -> Path:
    """Plays one episode of the ParallelEnv ``env`` with ``policy`` (``observations -> actions``;
    its ``reset(seed=...)`` is called first if it has one) and writes every frame to ``path``
    (``.gif``), whatever ``env.render_mode`` is. Stops after ``max_steps`` steps if given.
    Returns the path written."""
    parallel = getattr(env, "unwrapped", env)
    if not hasattr(parallel, "render_frame"):
        raise TypeError(f"env: expected a uav_info_env ParallelEnv, got {type(env).__name__}")
    # Paths are only accumulated when something will draw them.
    parallel._track_paths = True
    observations, _ = parallel.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset(seed=seed)
    frames = [parallel.render_frame()]
    steps = 0
    while parallel.agents and (max_steps is None or steps < max_steps):
        observations, *_ = parallel.step(policy(observations))
        frames.append(parallel.render_frame())
        steps += 1
    return save_animation(frames, path, fps=parallel.metadata["render_fps"])
