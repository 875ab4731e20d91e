"""Where a UAV's sensor must be to read a target, for the upper bound (`uav_info_env.benchmark.bound`;
docs/baselines.md, "The upper bound", steps 1-2): each UAV's *reading region* of each target, the
distance from a start to it and a lower bound on the distance between two of them.

A UAV reads a target only when its field of view, placed at its gimbal-stabilised (level, turned by
yaw) body, intersects the target's shape, which lies within ``ρ`` of the target's centre
(`shape_radius`), and only while its body is inside the workspace (leaving it is a collision, which
ends the UAV). For a downward cone of half-angle ``α`` and depth ``L`` (a frustum: the cone through
its far corners) whose sensor is ``h`` above the centre, a point of the FOV within ``ρ`` of the centre
lies at a depth in ``[h − ρ, h + ρ] ∩ [0, L]``, so the sensor is at most
``ρ + tan α · min(h + ρ, L)`` from the centre horizontally and ``h ∈ [−ρ, min(L + ρ, z_top − z_c)]``:
a cone opening upwards, cut by the flight ceiling ``z_top``. For a ball or box FOV the region is the
ball of radius (the FOV's farthest point from the sensor) + ``ρ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

# GJK's contact tolerance in the engine's intersection test is far below this: the regions are
# widened by it so that a reading the engine counts at the region's very edge is inside.
MARGIN = 1e-6


def shape_radius(shape: dict) -> float:
    """The largest distance (m) from a target or obstacle shape's centre to any of its points."""
    kind = shape["kind"]
    if kind == "ball":
        return float(shape["radius"])
    if kind == "cuboid":
        return float(np.linalg.norm(shape["half_extents"]))
    if kind == "cylinder":
        return math.hypot(shape["radius"], shape["half_height"])
    if kind == "capsule":
        return float(shape["radius"] + shape["half_height"])
    if kind == "wall":
        return 0.5 * math.sqrt(shape["length"] ** 2 + shape["thickness"] ** 2 + shape["height"] ** 2)
    raise ParameterError(f"shape.kind: unknown kind {kind!r}")


@dataclass(frozen=True)
class ReadingRegion:
    """A solid of revolution about the vertical line through ``centre`` that holds every sensor
    position from which a UAV can read the target there. In the meridian half-plane (``r`` the
    horizontal distance from the axis, ``h`` the height above ``centre``) it is the convex polygon
    ``outline`` (counter-clockwise, its first edge on the axis side ``r = 0`` or degenerate), and it
    lies in the cylinder of radius ``radius`` between heights ``bottom`` and ``top``. For a ball or
    box FOV the region is instead the ball of radius ``ball`` about ``centre`` (the flight ceiling
    is then not used: a larger set, so distances stay lower bounds)."""

    centre: tuple[float, float, float]
    outline: tuple[tuple[float, float], ...]
    ball: float | None = None  # for a ball or box FOV: the region is this ball (radius, m)

    @property
    def radius(self) -> float:
        """The region's largest horizontal distance from its axis (m)."""
        return self.ball if self.ball is not None else max(r for r, _ in self.outline)

    @property
    def bottom(self) -> float:
        """The region's lowest height above the centre (m)."""
        return -self.ball if self.ball is not None else min(h for _, h in self.outline)

    @property
    def top(self) -> float:
        """The region's highest height above the centre (m)."""
        return self.ball if self.ball is not None else max(h for _, h in self.outline)

    @property
    def empty(self) -> bool:
        """Whether no sensor position can read the target (the ceiling is below the region)."""
        return self.top < self.bottom

    def distance_from(self, point: np.ndarray) -> float:
        """The distance (m) from ``point`` to the region (0 inside; ``inf`` if it is empty): the
        distance in the meridian half-plane from ``(r, h)`` to the convex outline."""
        if self.empty:
            return math.inf
        offset = np.asarray(point, dtype=float) - np.asarray(self.centre)
        if self.ball is not None:
            return max(0.0, float(np.linalg.norm(offset)) - self.ball)
        return _polygon_distance((math.hypot(offset[0], offset[1]), float(offset[2])), self.outline)

    def distance_to(self, other: ReadingRegion) -> float:
        """A lower bound (m) on the distance between a point of this region and one of ``other``:
        the distance between their bounding vertical cylinders."""
        if self.empty or other.empty:
            return math.inf
        a, b = np.asarray(self.centre), np.asarray(other.centre)
        if self.ball is not None and other.ball is not None:
            return max(0.0, float(np.linalg.norm(a - b)) - self.ball - other.ball)
        across = max(0.0, math.hypot(*(a[:2] - b[:2])) - self.radius - other.radius)
        low, high = a[2] + self.bottom, a[2] + self.top
        other_low, other_high = b[2] + other.bottom, b[2] + other.top
        vertical = max(0.0, other_low - high, low - other_high)
        return math.hypot(across, vertical)


def reading_region(fov: dict, centre: np.ndarray, radius: float, ceiling: float = math.inf) -> ReadingRegion:
    """The reading region (module doc) of a target of shape radius ``radius`` (m) at ``centre`` for
    a UAV with the scenario FOV spec ``fov``, whose body never rises above ``ceiling`` (m, the
    workspace top)."""
    c = (float(centre[0]), float(centre[1]), float(centre[2]))
    top_allowed = ceiling - c[2] + MARGIN
    shape = fov["shape"]
    rho = radius + MARGIN
    if shape in ("cone", "frustum"):
        depth = float(fov["range"])
        if shape == "cone":
            slope = math.tan(fov["half_angle"])
        else:
            slope = math.hypot(math.tan(fov["half_angle_x"]), math.tan(fov["half_angle_y"]))
        top = min(depth + rho, top_allowed)
        if top < -rho:
            return ReadingRegion(c, ((0.0, -rho), (0.0, top)))  # empty: top below bottom
        bend = min(top, depth - rho)  # above this height the cone's base disc limits the reach
        outline = [(0.0, -rho), (rho, -rho)]
        if bend > -rho:
            outline.append((rho + slope * (bend + rho), bend))
        outline += [(rho + slope * min(top + rho, depth), top), (0.0, top)]
        return ReadingRegion(c, tuple(outline))
    if shape == "ball":
        reach = float(np.linalg.norm(fov.get("center", [0.0, 0.0, 0.0])) + fov["radius"])
    elif shape == "box":
        reach = float(np.linalg.norm(fov.get("center", [0.0, 0.0, 0.0])) + np.linalg.norm(fov["half_extents"]))
    else:
        raise ParameterError(f"fov.shape: unknown shape {shape!r}")
    return ReadingRegion(c, (), ball=reach + rho)


def _polygon_distance(point: tuple[float, float], outline: tuple[tuple[float, float], ...]) -> float:
    """The distance from ``point`` to the convex polygon ``outline`` (counter-clockwise), 0 inside."""
    px, py = point
    inside = True
    best = math.inf
    n = len(outline)
    for i in range(n):
        (ax, ay), (bx, by) = outline[i], outline[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        length2 = ex * ex + ey * ey
        if length2 == 0.0:
            best = min(best, math.hypot(px - ax, py - ay))
            continue
        if ex * (py - ay) - ey * (px - ax) < 0.0:
            inside = False
        s = min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / length2))
        best = min(best, math.hypot(px - ax - s * ex, py - ay - s * ey))
    return 0.0 if inside else best


def distance_to_reading_region(
    start: np.ndarray, centre: np.ndarray, fov: dict, radius: float, ceiling: float = math.inf
) -> float:
    """A lower bound (m) on how far a UAV starting at ``start`` must move before its field of view
    ``fov`` can intersect a shape within ``radius`` of ``centre``: the distance from ``start`` to
    the reading region (module doc)."""
    return reading_region(fov, centre, radius, ceiling).distance_from(start)
