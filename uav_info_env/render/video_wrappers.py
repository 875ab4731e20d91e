"""Gymnasium ``RecordVideo``-style wrappers: episodes of the ParallelEnv, and stretches of steps
of the vector envs (world 0, or a tiled grid of worlds), written as ``.mp4`` or ``.gif`` files
into a folder while the env is used as usual."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from pettingzoo.utils.wrappers import BaseParallelWrapper

from .._core import state_layout
from ..errors import ParameterError, ParameterTypeError
from ..layout import Layout
from .scene import SceneStatics, scene_from_state
from .top_down import render_top_down, render_top_down_image
from .video import VideoWriter, check_video_path


def capped_cubic_video_schedule(episode_id: int) -> bool:
    """Gymnasium's default episode trigger: the cubes 0, 1, 8, 27, … below 1000, then every
    1000th episode (Gymnasium's own copy needs moviepy)."""
    if episode_id < 1000:
        return round(episode_id ** (1 / 3)) ** 3 == episode_id
    return episode_id % 1000 == 0


def video_path(folder: str | os.PathLike[str], prefix: str, index: int, video_format: str) -> Path:
    return check_video_path(Path(folder) / f"{prefix}-{index}.{video_format.lstrip('.')}")


class RecordVideo(BaseParallelWrapper):
    """Records episodes of a uav_info_env ParallelEnv as videos, like Gymnasium's
    ``RecordVideo``: episode ``k`` (counted from 0 by ``reset``) is written to
    ``video_folder/{name_prefix}-{k}.{video_format}`` when ``episode_trigger(k)`` is true
    (default: [`capped_cubic_video_schedule`][uav_info_env.render.video_wrappers.capped_cubic_video_schedule], episodes 0, 1, 8, 27, …, 1000, 2000, …).
    A video has the frame after ``reset`` and one per step; it is finished when the episode
    ends (``env.agents`` empty), at the next ``reset`` or at ``close``. ``videos`` lists the
    files written."""

    def __init__(
        self,
        env: Any,
        video_folder: str | os.PathLike[str],
        episode_trigger: Callable[[int], bool] | None = None,
        name_prefix: str = "episode",
        video_format: str = "mp4",
        fps: float | None = None,
    ) -> None:
        super().__init__(env)
        if not hasattr(env.unwrapped, "render_frame"):
            raise ParameterTypeError(f"env: expected a uav_info_env ParallelEnv, got {type(env).__name__}")
        self.video_folder = Path(video_folder)
        self.episode_trigger = episode_trigger or capped_cubic_video_schedule
        self.name_prefix = name_prefix
        self.video_format = video_format
        video_path(self.video_folder, name_prefix, 0, video_format)  # rejects a bad format now
        self.fps = fps or env.unwrapped.metadata["render_fps"]
        self.episode_id = -1
        self.videos: list[Path] = []
        self._writer: VideoWriter | None = None

    def reset(self, seed: int | None = None, options: dict | None = None):
        self._finish()
        self.episode_id += 1
        base = self.env.unwrapped
        if self.episode_trigger(self.episode_id):
            base._track_paths = True
            self._writer = VideoWriter(
                video_path(self.video_folder, self.name_prefix, self.episode_id, self.video_format), self.fps
            )
        result = self.env.reset(seed=seed, options=options)
        if self._writer is not None:
            self._writer.append(render_top_down_image(base.scene()))
        return result

    def step(self, actions):
        result = self.env.step(actions)
        if self._writer is not None:
            self._writer.append(render_top_down_image(self.env.unwrapped.scene()))
            if not self.env.agents:
                self._finish()
        return result

    def close(self) -> None:
        self._finish()
        self.env.close()

    def _finish(self) -> None:
        if self._writer is not None:
            self.videos.append(self._writer.close())
            self._writer = None


def find_batch(env: Any) -> Any:
    """The ``_core.BatchWorld`` inside a vector env (``UavBatchEnv``, ``UavVectorEnv``,
    ``UavSb3VecEnv``, or a wrapper of one)."""
    seen = env
    for _ in range(8):
        batch = getattr(seen, "batch", None)
        if batch is not None and hasattr(batch, "state") and hasattr(batch, "num_envs"):
            return batch
        seen = getattr(seen, "env", None)
        if seen is None:
            break
    raise ParameterTypeError(
        f"env: expected a uav_info_env vector env (UavBatchEnv, UavVectorEnv, UavSb3VecEnv), got {type(env).__name__}"
    )


class RecordVectorVideo:
    """Records a vector env's worlds as videos while it runs: ``worlds=0`` (one world, default),
    a list of world indices, or ``"grid"`` (the first ``max_tiles`` worlds tiled in a square
    grid). A video starts at ``reset`` or at any step ``s`` (counted over the wrapper's life)
    with ``step_trigger(s)`` true (default: only at the first reset) and holds its first frame
    plus ``video_length`` steps; it is written to ``video_folder/{name_prefix}-{s}.{format}``.
    Frames are drawn from the batch's global ``state()``, so recording costs one state read and
    one top-down drawing per world shown. Every other attribute is the wrapped env's."""

    def __init__(
        self,
        env: Any,
        video_folder: str | os.PathLike[str],
        worlds: int | Sequence[int] | str = 0,
        video_length: int = 200,
        step_trigger: Callable[[int], bool] | None = None,
        name_prefix: str = "vector",
        video_format: str = "mp4",
        fps: float | None = None,
        tile_size: int = 320,
        max_tiles: int = 16,
    ) -> None:
        self.env = env
        self.batch = find_batch(env)
        num_worlds = self.batch.num_envs
        if worlds == "grid":
            self.worlds = list(range(min(num_worlds, max_tiles)))
        elif isinstance(worlds, (int, np.integer)):
            self.worlds = [int(worlds)]
        else:
            self.worlds = [int(w) for w in worlds]
        for w in self.worlds:
            if not 0 <= w < num_worlds:
                raise ParameterError(f"worlds: world {w} does not exist (the env has {num_worlds})")
        if video_length < 1:
            raise ParameterError(f"video_length: must be >= 1, got {video_length}")
        video_path(video_folder, name_prefix, 0, video_format)
        self.video_folder = Path(video_folder)
        self.video_length = int(video_length)
        self.step_trigger = step_trigger or (lambda step: step == 0)
        self.name_prefix = name_prefix
        self.video_format = video_format
        scenario = self.batch.scenario
        self.fps = fps or 1.0 / scenario.decision_period
        self.tile_size = int(tile_size)
        self.columns = math.ceil(math.sqrt(len(self.worlds)))
        self.statics = SceneStatics.from_scenario(scenario)
        self.layout = Layout(state_layout(scenario))
        self.step_id = 0
        self.videos: list[Path] = []
        self._writer: VideoWriter | None = None
        self._frames_left = 0
        self._paths: dict[int, list[np.ndarray]] = {}
        self._last_steps = np.zeros(num_worlds, dtype=np.int64)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)

    def frame(self) -> np.ndarray:
        """The current picture: one world's top-down frame, or the grid of them."""
        states = self.batch.state()
        steps = np.asarray(self.batch.steps(), dtype=np.int64)
        size = self.tile_size if len(self.worlds) > 1 else max(self.tile_size, 640)
        tiles = []
        for w in self.worlds:
            scene = scene_from_state(self.statics, self.layout, states[w], caption=f"world {w}, step {steps[w]}")
            path = self._paths.setdefault(w, [])
            if steps[w] < self._last_steps[w] or not path:
                path.clear()  # the world started a new episode
            path.append(scene.uav_positions.copy())
            scene.uav_paths = [np.array(p) for p in zip(*path)]
            tiles.append(render_top_down(scene, size, size))
        self._last_steps = steps
        if len(tiles) == 1:
            return tiles[0]
        rows = math.ceil(len(tiles) / self.columns)
        grid = np.full((rows * size, self.columns * size, 3), 255, dtype=np.uint8)
        for k, tile in enumerate(tiles):
            r, c = divmod(k, self.columns)
            grid[r * size : (r + 1) * size, c * size : (c + 1) * size] = tile
        return grid

    def reset(self, *args: Any, **kwargs: Any):
        result = self.env.reset(*args, **kwargs)
        self._paths.clear()
        self._maybe_start()
        return result

    def step(self, *args: Any, **kwargs: Any):
        result = self.env.step(*args, **kwargs)
        self.step_id += 1
        if self._writer is not None:
            self._writer.append(self.frame())
            self._frames_left -= 1
            if self._frames_left == 0:
                self._finish()
        else:
            self._maybe_start()
        return result

    def close(self) -> None:
        self._finish()
        self.env.close()

    def _maybe_start(self) -> None:
        if self._writer is None and self.step_trigger(self.step_id):
            self._writer = VideoWriter(
                video_path(self.video_folder, self.name_prefix, self.step_id, self.video_format), self.fps
            )
            self._writer.append(self.frame())
            self._frames_left = self.video_length

    def _finish(self) -> None:
        if self._writer is not None:
            self.videos.append(self._writer.close())
            self._writer = None
