"""Top-down rendering of a world snapshot to an RGB frame (PIL; no display needed).

The env turns the engine's state into a :class:`Scene` and calls :func:`render_top_down`;
``render_mode="rgb_array"`` returns that frame, ``"human"`` shows it in a matplotlib window, and
:func:`save_animation` writes a list of frames as a GIF.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
from PIL import Image, ImageDraw

BACKGROUND = (246, 246, 242)
GRID = (225, 225, 218)
STATIC_OBSTACLE = (90, 90, 98)
MOVING_OBSTACLE = (170, 95, 40)
UNKNOWN_OUTLINE = (160, 160, 160)
UAV_COLOURS = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (23, 190, 207),
    (188, 189, 34),
    (227, 119, 194),
    (127, 127, 127),
]


@dataclass
class ObstacleFootprint:
    """An obstacle as seen from above: a rotated rectangle (``half_extents`` x, y) or a disc."""

    center: np.ndarray
    yaw: float = 0.0
    half_extents: tuple[float, float] | None = None
    radius: float | None = None
    moving: bool = False
    known: bool = True


@dataclass
class Scene:
    """What one frame shows. Positions in metres, world frame (z up)."""

    workspace_min: np.ndarray
    workspace_max: np.ndarray
    uav_positions: np.ndarray
    uav_yaws: np.ndarray
    uav_alive: np.ndarray
    fov_radii: np.ndarray
    target_positions: np.ndarray
    target_radii: np.ndarray
    target_entropy: np.ndarray
    max_entropy: float
    target_known: np.ndarray
    obstacles: list[ObstacleFootprint] = field(default_factory=list)
    uav_paths: list[np.ndarray] = field(default_factory=list)
    caption: str = ""


def entropy_colour(fraction: float) -> tuple[int, int, int]:
    """Red for a target still fully uncertain (fraction 1), through amber, to green (0)."""
    f = min(max(fraction, 0.0), 1.0)
    stops = [(0.0, (40, 170, 70)), (0.5, (240, 180, 30)), (1.0, (215, 50, 40))]
    for (f0, c0), (f1, c1) in zip(stops, stops[1:]):
        if f <= f1:
            t = (f - f0) / (f1 - f0)
            return tuple(int(round(a + t * (b - a))) for a, b in zip(c0, c1))  # type: ignore[return-value]
    return stops[-1][1]


def render_top_down(scene: Scene, width: int = 640, height: int = 640) -> np.ndarray:
    """Draws ``scene`` seen from above; returns an ``(height, width, 3)`` uint8 array."""
    lo, hi = np.asarray(scene.workspace_min, float), np.asarray(scene.workspace_max, float)
    margin = 12
    caption_h = 22 if scene.caption else 0
    span = max(hi[0] - lo[0], 1e-9), max(hi[1] - lo[1], 1e-9)
    scale = min((width - 2 * margin) / span[0], (height - 2 * margin - caption_h) / span[1])
    x0 = (width - scale * span[0]) / 2
    y0 = caption_h + (height - caption_h - scale * span[1]) / 2

    def px(p) -> tuple[float, float]:
        return (x0 + (p[0] - lo[0]) * scale, y0 + (hi[1] - p[1]) * scale)

    image = Image.new("RGB", (width, height), BACKGROUND)
    draw = ImageDraw.Draw(image, "RGBA")
    step = 10 ** math.floor(math.log10(max(span) / 2)) if max(span) > 0 else 1.0
    for gx in np.arange(math.ceil(lo[0] / step) * step, hi[0] + 1e-9, step):
        draw.line([px((gx, lo[1])), px((gx, hi[1]))], fill=GRID)
    for gy in np.arange(math.ceil(lo[1] / step) * step, hi[1] + 1e-9, step):
        draw.line([px((lo[0], gy)), px((hi[0], gy))], fill=GRID)
    draw.rectangle([px((lo[0], hi[1])), px((hi[0], lo[1]))], outline=(120, 120, 120), width=2)

    for ob in scene.obstacles:
        fill = MOVING_OBSTACLE if ob.moving else STATIC_OBSTACLE
        outline = None if ob.known else UNKNOWN_OUTLINE
        if not ob.known:
            fill = fill + (70,)
        if ob.half_extents is not None:
            hx, hy = ob.half_extents
            c, s = math.cos(ob.yaw), math.sin(ob.yaw)
            corners = [
                (ob.center[0] + c * dx - s * dy, ob.center[1] + s * dx + c * dy)
                for dx, dy in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))
            ]
            draw.polygon([px(p) for p in corners], fill=fill, outline=outline)
        else:
            r = (ob.radius or 0.0) * scale
            cx, cy = px(ob.center)
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=fill, outline=outline)

    for pos, radius, h, known in zip(
        scene.target_positions, scene.target_radii, scene.target_entropy, scene.target_known
    ):
        r = max(radius * scale, 4.0)
        cx, cy = px(pos)
        colour = entropy_colour(h / scene.max_entropy if scene.max_entropy > 0 else 0.0)
        if known:
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=colour, outline=(30, 30, 30))
        else:
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], outline=UNKNOWN_OUTLINE, width=2)

    for i, path in enumerate(scene.uav_paths):
        if len(path) > 1:
            colour = UAV_COLOURS[i % len(UAV_COLOURS)]
            draw.line([px(p) for p in path], fill=colour + (160,), width=2)

    for i, (pos, yaw, alive, fov) in enumerate(
        zip(scene.uav_positions, scene.uav_yaws, scene.uav_alive, scene.fov_radii)
    ):
        colour = UAV_COLOURS[i % len(UAV_COLOURS)]
        cx, cy = px(pos)
        if fov > 0:
            r = fov * scale
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=colour + (40,), outline=colour + (120,))
        size = 7.0
        tip = (cx + size * math.cos(yaw), cy - size * math.sin(yaw))
        left = (cx + size * math.cos(yaw + 2.5), cy - size * math.sin(yaw + 2.5))
        right = (cx + size * math.cos(yaw - 2.5), cy - size * math.sin(yaw - 2.5))
        if alive:
            draw.polygon([tip, left, right], fill=colour, outline=(20, 20, 20))
        else:
            draw.line([(cx - size, cy - size), (cx + size, cy + size)], fill=colour, width=3)
            draw.line([(cx - size, cy + size), (cx + size, cy - size)], fill=colour, width=3)

    if scene.caption:
        draw.text((margin, 4), scene.caption, fill=(20, 20, 20))
    return np.asarray(image, dtype=np.uint8)


def save_animation(frames: Sequence[np.ndarray], path: str | Path, fps: int = 10) -> Path:
    """Writes ``frames`` (H x W x 3 uint8) as an animated GIF."""
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"path: only .gif animations are supported, got {path.suffix!r}")
    if not frames:
        raise ValueError("frames: nothing to save, the episode produced no frame")
    path.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0, optimize=True
    )
    return path
