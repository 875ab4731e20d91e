"""Top-down frames of a world ([`Scene`][uav_info_env.render.scene.Scene]) as RGB arrays, drawn with
Pillow (a core dependency: ``rgb_array`` rendering needs no optional package, and a frame costs
milliseconds, so videos of long episodes are cheap).

A frame has axes in metres, a scale bar, a legend (UAV, FOV footprint, obstacle known / unknown /
moving, target unknown), the target-entropy colour bar, each UAV labelled with its sensor, and a
side strip with every UAV's altitude. What does not change from frame to frame (axes, legend,
colour bar, the strip's scale) is drawn once per layout and reused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from .scene import ObstacleFootprint, Scene  # noqa: F401 (ObstacleFootprint: re-exported)

BACKGROUND = (255, 255, 255)
MAP_BACKGROUND = (246, 246, 242)
GRID = (225, 225, 218)
INK = (40, 40, 40)
STATIC_OBSTACLE = (90, 90, 98)
MOVING_OBSTACLE = (170, 95, 40)
UNKNOWN_OUTLINE = (150, 150, 150)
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
ENTROPY_STOPS = [(0.0, (40, 170, 70)), (0.5, (240, 180, 30)), (1.0, (215, 50, 40))]


def entropy_colour(fraction: float) -> tuple[int, int, int]:
    """Red for a target still fully uncertain (fraction 1), through amber, to green (0)."""
    f = min(max(fraction, 0.0), 1.0)
    for (f0, c0), (f1, c1) in zip(ENTROPY_STOPS, ENTROPY_STOPS[1:]):
        if f <= f1:
            t = (f - f0) / (f1 - f0)
            return tuple(int(round(a + t * (b - a))) for a, b in zip(c0, c1))  # type: ignore[return-value]
    return ENTROPY_STOPS[-1][1]


def uav_colour(index: int) -> tuple[int, int, int]:
    return UAV_COLOURS[index % len(UAV_COLOURS)]


@lru_cache(maxsize=8)
def font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


@lru_cache(maxsize=256)
def text_mask(text: str, size: int) -> Image.Image:
    """``text`` as an antialiased mask, rendered once (labels repeat on every frame)."""
    face = font(size)
    left, top, right, bottom = face.getbbox(text)
    mask = Image.new("L", (max(int(right), 1), max(int(bottom), 1)), 0)
    ImageDraw.Draw(mask).text((0, 0), text, fill=255, font=face)
    return mask


def paste_text(image: Image.Image, xy: tuple[float, float], text: str, colour, size: int) -> None:
    image.paste(colour, (int(round(xy[0])), int(round(xy[1]))), text_mask(text, size))


@lru_cache(maxsize=64)
def advance(character: str, size: int) -> float:
    return font(size).getlength(character)


def paste_line(image: Image.Image, xy: tuple[float, float], text: str, colour, size: int) -> None:
    """A line that changes every frame (the caption), glyph by glyph from the mask cache."""
    x, y = xy
    for character in text:
        if not character.isspace():
            paste_text(image, (x, y), character, colour, size)
        x += advance(character, size)


def nice_step(span: float, ticks: int) -> float:
    """A 1-2-5 step giving about ``ticks`` intervals over ``span``."""
    raw = span / max(ticks, 1)
    power = 10 ** math.floor(math.log10(raw)) if raw > 0 else 1.0
    for multiple in (1, 2, 5, 10):
        if raw <= multiple * power:
            return multiple * power
    return 10 * power


@dataclass(frozen=True)
class FrameLayout:
    """Where the parts of a frame go, in pixels, and the map's metres-to-pixels transform."""

    width: int
    height: int
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    caption_h = 34
    legend_h = 38
    axis_w = 34
    axis_h = 28
    panel_w = 96

    @cached_property
    def scale(self) -> float:
        span_x, span_y = self.span
        free_w = self.width - self.axis_w - self.panel_w - 8
        free_h = self.height - self.caption_h - self.axis_h - self.legend_h - 6
        return max(min(free_w / span_x, free_h / span_y), 1e-6)

    @cached_property
    def span(self) -> tuple[float, float]:
        return max(self.hi[0] - self.lo[0], 1e-9), max(self.hi[1] - self.lo[1], 1e-9)

    @cached_property
    def map_box(self) -> tuple[float, float, float, float]:
        span_x, span_y = self.span
        x0 = self.axis_w + 2
        y0 = self.caption_h + 2
        return x0, y0, x0 + self.scale * span_x, y0 + self.scale * span_y

    def px(self, p) -> tuple[float, float]:
        x0, y0, _, _ = self.map_box
        return (x0 + (p[0] - self.lo[0]) * self.scale, y0 + (self.hi[1] - p[1]) * self.scale)

    def polyline(self, points: np.ndarray) -> list[tuple[float, float]]:
        """``px`` of many points at once (paths)."""
        x0, y0, _, _ = self.map_box
        points = np.asarray(points, dtype=float)
        xy = np.empty((len(points), 2))
        xy[:, 0] = x0 + (points[:, 0] - self.lo[0]) * self.scale
        xy[:, 1] = y0 + (self.hi[1] - points[:, 1]) * self.scale
        return list(map(tuple, xy))

    @cached_property
    def panel_x(self) -> float:
        return self.map_box[2] + 10

    @cached_property
    def strip_box(self) -> tuple[float, float, float, float]:
        """The altitude strip (right half of the side panel)."""
        _, y0, _, y1 = self.map_box
        x = self.panel_x + self.panel_w / 2 + 4
        return x, y0 + 14, x + 12, y1 - 4

    @cached_property
    def colour_bar_box(self) -> tuple[float, float, float, float]:
        _, y0, _, y1 = self.map_box
        x = self.panel_x
        return x, y0 + 14, x + 12, y1 - 4

    def altitude_y(self, z: float) -> float:
        _, top, _, bottom = self.strip_box
        f = (z - self.lo[2]) / max(self.hi[2] - self.lo[2], 1e-9)
        return bottom - min(max(f, 0.0), 1.0) * (bottom - top)


@lru_cache(maxsize=16)
def background(layout: FrameLayout, max_entropy: float) -> Image.Image:
    """Everything that does not change between frames of one layout."""
    image = Image.new("RGB", (layout.width, layout.height), BACKGROUND)
    draw = ImageDraw.Draw(image, "RGBA")
    small, tiny = font(11), font(10)
    x0, y0, x1, y1 = layout.map_box
    draw.rectangle([x0, y0, x1, y1], fill=MAP_BACKGROUND)
    lo, hi = layout.lo, layout.hi

    # Axes in metres: a grid line and a label at every tick.
    for axis in (0, 1):
        step = nice_step(hi[axis] - lo[axis], 5)
        value = math.ceil(lo[axis] / step) * step
        while value <= hi[axis] + 1e-9:
            label = f"{value:g}"
            if axis == 0:
                x, _ = layout.px((value, lo[1]))
                draw.line([(x, y0), (x, y1)], fill=GRID)
                draw.line([(x, y1), (x, y1 + 3)], fill=INK)
                w = draw.textlength(label, font=tiny)
                draw.text((x - w / 2, y1 + 3), label, fill=INK, font=tiny)
            else:
                _, y = layout.px((lo[0], value))
                draw.line([(x0, y), (x1, y)], fill=GRID)
                draw.line([(x0 - 3, y), (x0, y)], fill=INK)
                w = draw.textlength(label, font=tiny)
                draw.text((x0 - 5 - w, y - 6), label, fill=INK, font=tiny)
            value += step
    draw.rectangle([x0, y0, x1, y1], outline=(120, 120, 120), width=1)
    draw.text(((x0 + x1) / 2 - 12, y1 + 15), "x (m)", fill=INK, font=tiny)
    draw.text((4, y0 - 15), "y (m)", fill=INK, font=tiny)

    # Scale bar, bottom left inside the map.
    length = nice_step(hi[0] - lo[0], 5)
    bx, by = x0 + 8, y1 - 10
    draw.rectangle([bx, by - 3, bx + length * layout.scale, by], fill=INK)
    draw.text((bx, by - 16), f"{length:g} m", fill=INK, font=tiny)

    # Entropy colour bar: red (uncertain) at the top, green (classified) at the bottom.
    cx0, cy0, cx1, cy1 = layout.colour_bar_box
    for y in range(int(cy0), int(cy1) + 1):
        fraction = (cy1 - y) / max(cy1 - cy0, 1)
        draw.line([(cx0, y), (cx1, y)], fill=entropy_colour(fraction))
    draw.rectangle([cx0, cy0, cx1, cy1], outline=INK)
    draw.text((cx0 - 2, cy0 - 14), "H bits", fill=INK, font=tiny)
    for fraction in (0.0, 0.5, 1.0):
        y = cy1 - fraction * (cy1 - cy0)
        draw.text((cx1 + 2, y - 6), f"{fraction * max_entropy:g}", fill=INK, font=tiny)

    # Altitude strip: the workspace's height, ticked in metres.
    sx0, sy0, sx1, sy1 = layout.strip_box
    draw.rectangle([sx0, sy0, sx1, sy1], fill=MAP_BACKGROUND, outline=INK)
    draw.text((sx0 - 4, sy0 - 14), "z (m)", fill=INK, font=tiny)
    step = nice_step(hi[2] - lo[2], 4)
    value = math.ceil(lo[2] / step) * step
    while value <= hi[2] + 1e-9:
        y = layout.altitude_y(value)
        draw.line([(sx1, y), (sx1 + 3, y)], fill=INK)
        draw.text((sx1 + 5, y - 6), f"{value:g}", fill=INK, font=tiny)
        value += step

    # Legend, under the map's x axis.
    ly = y1 + layout.axis_h + 4
    items = [
        ("uav", "UAV (label: sensor)"),
        ("down", "UAV down"),
        ("fov", "FOV footprint"),
        ("known", "obstacle"),
        ("unknown", "not yet discovered"),
        ("moving", "moving obstacle"),
        ("target", "target (colour: H)"),
        ("hidden", "target undiscovered"),
    ]
    column_w = (layout.width - 8) / 4
    for k, (kind, text) in enumerate(items):
        x = 6 + (k % 4) * column_w
        y = ly + (k // 4) * 17
        legend_icon(draw, kind, x + 6, y + 7)
        draw.text((x + 16, y), text, fill=INK, font=small)
    return image


def legend_icon(draw: ImageDraw.ImageDraw, kind: str, cx: float, cy: float) -> None:
    colour = uav_colour(0)
    if kind == "uav":
        uav_marker(draw, cx, cy, 0.0, colour, True)
    elif kind == "down":
        uav_marker(draw, cx, cy, 0.0, colour, False)
    elif kind == "fov":
        draw.ellipse([cx - 6, cy - 6, cx + 6, cy + 6], fill=colour + (40,), outline=colour + (140,))
    elif kind in ("known", "unknown", "moving"):
        fill = MOVING_OBSTACLE if kind == "moving" else STATIC_OBSTACLE
        if kind == "unknown":
            draw.rectangle([cx - 6, cy - 5, cx + 6, cy + 5], fill=fill + (70,), outline=UNKNOWN_OUTLINE)
        else:
            draw.rectangle([cx - 6, cy - 5, cx + 6, cy + 5], fill=fill)
    elif kind == "target":
        draw.ellipse([cx - 5, cy - 5, cx + 5, cy + 5], fill=entropy_colour(1.0), outline=(30, 30, 30))
    elif kind == "hidden":
        draw.ellipse([cx - 5, cy - 5, cx + 5, cy + 5], outline=UNKNOWN_OUTLINE, width=2)


def uav_marker(draw, cx: float, cy: float, yaw: float, colour, alive: bool, size: float = 7.0) -> None:
    if alive:
        tip = (cx + size * math.cos(yaw), cy - size * math.sin(yaw))
        left = (cx + size * math.cos(yaw + 2.5), cy - size * math.sin(yaw + 2.5))
        right = (cx + size * math.cos(yaw - 2.5), cy - size * math.sin(yaw - 2.5))
        draw.polygon([tip, left, right], fill=colour, outline=(20, 20, 20))
    else:
        draw.line([(cx - size, cy - size), (cx + size, cy + size)], fill=colour, width=3)
        draw.line([(cx - size, cy + size), (cx + size, cy - size)], fill=colour, width=3)


def draw_obstacle(draw, layout: FrameLayout, ob: ObstacleFootprint) -> None:
    fill: tuple[int, ...] = MOVING_OBSTACLE if ob.moving else STATIC_OBSTACLE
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
        draw.polygon([layout.px(p) for p in corners], fill=fill, outline=outline)
    else:
        r = (ob.radius or 0.0) * layout.scale
        cx, cy = layout.px(ob.center)
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=fill, outline=outline)


def render_top_down(scene: Scene, width: int = 640, height: int = 640) -> np.ndarray:
    """Draws ``scene`` seen from above; returns an ``(height, width, 3)`` uint8 array."""
    return np.asarray(render_top_down_image(scene, width, height), dtype=np.uint8)


def render_top_down_image(scene: Scene, width: int = 640, height: int = 640) -> Image.Image:
    """[`render_top_down`][uav_info_env.render.top_down.render_top_down] as a Pillow image (what the video writers take without a copy)."""
    (x0, y0, z0), (x1, y1, z1) = map(float, scene.workspace_min), map(float, scene.workspace_max)
    layout = FrameLayout(width, height, (x0, y0, z0), (x1, y1, z1))
    image = background(layout, float(scene.max_entropy)).copy()
    draw = ImageDraw.Draw(image, "RGBA")
    for ob in scene.obstacles:
        draw_obstacle(draw, layout, ob)

    for pos, radius, h, known in zip(
        scene.target_positions, scene.target_radii, scene.target_entropy, scene.target_known
    ):
        r = max(radius * layout.scale, 4.0)
        cx, cy = layout.px(pos)
        if known:
            colour = entropy_colour(h / scene.max_entropy if scene.max_entropy > 0 else 0.0)
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=colour, outline=(30, 30, 30))
        else:
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], outline=UNKNOWN_OUTLINE, width=2)

    for i, path in enumerate(scene.uav_paths):
        if len(path) > 1:
            draw.line(layout.polyline(path), fill=uav_colour(i) + (160,), width=2)

    sx0, _, sx1, _ = layout.strip_box
    for i, (pos, yaw, alive, fov) in enumerate(
        zip(scene.uav_positions, scene.uav_yaws, scene.uav_alive, scene.fov_radii)
    ):
        colour = uav_colour(i)
        cx, cy = layout.px(pos)
        if fov > 0 and alive:
            r = fov * layout.scale
            draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=colour + (40,), outline=colour + (120,))
        uav_marker(draw, cx, cy, float(yaw), colour, bool(alive))
        label = scene.uav_labels[i] if i < len(scene.uav_labels) else f"uav_{i}"
        paste_text(image, (cx + 9, cy - 14), label, colour, 10)
        # Altitude strip: a marker at the UAV's height, its index beside it.
        y = layout.altitude_y(float(pos[2]))
        draw.polygon([(sx0 - 1, y - 4), (sx0 - 1, y + 4), (sx0 + 7, y)], fill=colour)
        paste_text(image, (sx0 - 10 - 6 * (i % 2), y - 6), str(i), colour, 10)

    if scene.caption:
        paste_line(image, (6, 3), scene.caption, INK, 12)
    return image
