"""Videos of frames: the file's suffix picks the format.

- ``.gif``: Pillow (a core dependency). Every frame is mapped, without dithering, to one palette
  made from the first frame (a top-down frame's colour bar holds every entropy colour), which
  costs a fraction of quantising each frame anew; the frames are kept until the file is
  written.
- ``.mp4``: H.264 (``libx264``, ``yuv420p``, so every browser and player opens it) through
  imageio-ffmpeg, whose wheel ships an ffmpeg binary (``pip install uav_info_env[plot]``); frames
  are streamed to the encoder as they come.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from ..errors import ParameterError
from ..optional import require

VIDEO_SUFFIXES = (".gif", ".mp4")


def check_video_path(path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        raise ParameterError(f"path: a video must end in {' or '.join(VIDEO_SUFFIXES)}, got {path.name!r}")
    return path


class VideoWriter:
    """Writes frames (H×W×3 uint8, all of one size) to ``path``: ``append`` each, then ``close``.
    Also a context manager."""

    def __init__(self, path: str | os.PathLike[str], fps: float = 10.0) -> None:
        self.path = check_video_path(path)
        if not fps > 0:
            raise ParameterError(f"fps: must be > 0, got {fps}")
        self.fps = float(fps)
        self.frames_written = 0
        self._gif_frames: list[Future[Image.Image]] = []
        self._quantiser: Any = None  # a ThreadPoolExecutor once a GIF is written
        self._palette: Image.Image | None = None
        self._encoder: Any = None  # imageio-ffmpeg's frame generator
        self._size: tuple[int, int] | None = None
        if self.path.suffix.lower() == ".mp4":
            self._ffmpeg = require("imageio_ffmpeg", "writing .mp4 videos")
        self.path.parent.mkdir(parents=True, exist_ok=True)

    def append(self, frame: np.ndarray | Image.Image) -> None:
        """Adds a frame: an (H, W, 3) uint8 array or an RGB Pillow image."""
        if isinstance(frame, Image.Image):
            if frame.mode != "RGB":
                raise ParameterError(f"frame: expected an RGB image, got mode {frame.mode}")
            image, size = frame, frame.size
        else:
            frame = np.asarray(frame)
            if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
                raise ParameterError(f"frame: expected an (H, W, 3) uint8 array, got {frame.shape} {frame.dtype}")
            image, size = None, (frame.shape[1], frame.shape[0])
        if self._size is None:
            self._size = size
        elif size != self._size:
            raise ParameterError(
                f"frame {self.frames_written}: size {size} differs from the first frame's {self._size}"
            )
        if self.path.suffix.lower() == ".gif":
            image = image or Image.fromarray(frame)
            if self._palette is None:
                self._palette = image.quantize(colors=255, method=Image.Quantize.FASTOCTREE)
                self._quantiser = ThreadPoolExecutor(max_workers=1)
            # Pillow releases the GIL while it maps colours: the next frame is drawn meanwhile.
            self._gif_frames.append(
                self._quantiser.submit(image.quantize, palette=self._palette, dither=Image.Dither.NONE)
            )
        else:
            if self._encoder is None:
                # yuv420p needs even sides; macro_block_size=2 pads odd ones by a pixel.
                self._encoder = self._ffmpeg.write_frames(
                    str(self.path),
                    size,
                    fps=self.fps,
                    codec="libx264",
                    pix_fmt_out="yuv420p",
                    quality=7,
                    macro_block_size=2,
                    ffmpeg_log_level="error",
                    output_params=["-preset", "veryfast"],
                )
                self._encoder.send(None)
            self._encoder.send(image.tobytes() if image is not None else np.ascontiguousarray(frame))
        self.frames_written += 1

    def close(self) -> Path:
        """Finishes the file; returns its path."""
        if self.frames_written == 0:
            raise ParameterError(f"{self.path.name}: nothing to write, no frame was appended")
        if self._gif_frames:
            first, *rest = [future.result() for future in self._gif_frames]
            self._quantiser.shutdown()
            first.save(self.path, save_all=True, append_images=rest, duration=round(1000 / self.fps), loop=0)
            self._gif_frames = []
        if self._encoder is not None:
            self._encoder.close()
            self._encoder = None
        return self.path

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, *exc) -> None:
        if exc[0] is None:
            self.close()
        elif self._encoder is not None:
            self._encoder.close()


def write_video(frames: Sequence[np.ndarray], path: str | os.PathLike[str], fps: float = 10.0) -> Path:
    """Writes ``frames`` as a ``.gif`` or ``.mp4`` (by the suffix); returns the path."""
    writer = VideoWriter(path, fps)
    for frame in frames:
        writer.append(frame)
    return writer.close()
