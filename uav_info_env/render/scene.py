"""What a picture of a world shows ([`Scene`][uav_info_env.render.scene.Scene]) and how it is read from the engine.

A scenario's fixed facts (workspace, shapes, sensors, FOVs) are read once into
[`SceneStatics`][uav_info_env.render.scene.SceneStatics]; a [`Scene`][uav_info_env.render.scene.Scene] adds one instant's state, taken either from a ``World``
([`scene_from_world`][uav_info_env.render.scene.scene_from_world], the ParallelEnv) or from one row of a batch's global state
([`scene_from_state`][uav_info_env.render.scene.scene_from_state], the vector envs, whose worlds are only reachable through ``state()``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class ObstacleFootprint:
    """An obstacle: a rotated box (``half_extents`` x, y) or a disc (``radius``) seen from above,
    spanning ``z_range`` (m) in height."""

    center: np.ndarray
    yaw: float = 0.0
    half_extents: tuple[float, float] | None = None
    radius: float | None = None
    moving: bool = False
    known: bool = True
    z_range: tuple[float, float] = (0.0, 0.0)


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
    uav_labels: list[str] = field(default_factory=list)


def fov_footprint_radius(fov: dict[str, Any], altitude: float) -> float:
    """Radius of the ground patch a field of view covers (for drawing), m. A downward cone or
    frustum sees ``depth · tan(half_angle)`` at the ground, its depth cut at the sensing range."""
    shape = fov.get("shape")
    if shape == "cone":
        return max(min(altitude, fov["range"]), 0.0) * float(np.tan(fov["half_angle"]))
    if shape == "frustum":
        half = max(fov["half_angle_x"], fov["half_angle_y"])
        return max(min(altitude, fov["range"]), 0.0) * float(np.tan(half))
    if shape == "ball":
        return float(fov["radius"])
    if shape == "box":
        return float(max(fov["half_extents"][:2]))
    return 0.0


def planar_extent(shape: dict[str, Any]) -> tuple[tuple[float, float] | None, float | None]:
    """(half extents x/y, or radius) of a solid shape seen from above."""
    kind = shape.get("kind")
    if kind == "cuboid":
        hx, hy, _ = shape["half_extents"]
        return (float(hx), float(hy)), None
    if kind == "wall":
        return (float(shape["length"]) / 2, float(shape["thickness"]) / 2), None
    return None, float(shape.get("radius", 0.5))


def half_height(shape: dict[str, Any]) -> float:
    """Half of a solid shape's vertical extent, m."""
    kind = shape.get("kind")
    if kind == "cuboid":
        return float(shape["half_extents"][2])
    if kind == "wall":
        return float(shape["height"]) / 2
    if kind == "cylinder":
        return float(shape["half_height"])
    if kind == "capsule":
        return float(shape["half_height"]) + float(shape["radius"])
    return float(shape.get("radius", 0.5))


def sensor_label(sensor: dict[str, Any]) -> str:
    """A short name of a sensor model for labels (ASCII: every font has it):
    ``wide sigma 5``, ``precise [5, 25] sigma 0.1``."""
    kind = sensor.get("kind")
    if kind == "gaussian":
        return f"wide sigma {sensor['sigma']:g}"
    if kind == "range_limited":
        return f"precise [{sensor['lo']}, {sensor['hi']}] sigma {sensor['sigma']:g}"
    return str(kind)


@dataclass
class SceneStatics:
    """The facts of a scenario that no step changes, read once from its dict form."""

    workspace_min: np.ndarray
    workspace_max: np.ndarray
    fov_specs: list[dict[str, Any]]
    uav_labels: list[str]
    target_radii: np.ndarray
    obstacle_specs: list[dict[str, Any]]
    obstacle_moving: np.ndarray
    max_entropy: float

    @classmethod
    def from_scenario(cls, scenario: Any) -> SceneStatics:
        spec = scenario.to_dict() if hasattr(scenario, "to_dict") else dict(scenario)
        radii = []
        for target in spec["targets"]:
            half, radius = planar_extent(target["shape"])
            radii.append(radius if radius is not None else max(half or (0.0,)))
        return cls(
            workspace_min=np.array(spec["workspace"]["min"], dtype=float),
            workspace_max=np.array(spec["workspace"]["max"], dtype=float),
            fov_specs=[u["fov"] for u in spec["uavs"]],
            uav_labels=[f"uav_{i} · {sensor_label(u['sensor'])}" for i, u in enumerate(spec["uavs"])],
            target_radii=np.array(radii, dtype=float),
            obstacle_specs=list(spec["obstacles"]),
            obstacle_moving=np.array(
                [o.get("motion", {}).get("kind", "static") != "static" for o in spec["obstacles"]],
                dtype=bool,
            ),
            max_entropy=float(np.log2(spec["num_classes"])),
        )

    def fov_radii(self, uav_positions: np.ndarray) -> np.ndarray:
        ground = self.workspace_min[2]
        return np.array([fov_footprint_radius(f, p[2] - ground) for f, p in zip(self.fov_specs, uav_positions)])

    def obstacles(self, centres: np.ndarray, known: np.ndarray) -> list[ObstacleFootprint]:
        footprints = []
        for spec, centre, is_known, moving in zip(self.obstacle_specs, centres, known, self.obstacle_moving):
            half, radius = planar_extent(spec["shape"])
            dz = half_height(spec["shape"])
            footprints.append(
                ObstacleFootprint(
                    center=np.asarray(centre, dtype=float),
                    yaw=float(spec.get("yaw", 0.0)),
                    half_extents=half,
                    radius=radius,
                    moving=bool(moving),
                    known=bool(is_known),
                    z_range=(float(centre[2]) - dz, float(centre[2]) + dz),
                )
            )
        return footprints

    def scene(
        self,
        uav_positions: np.ndarray,
        uav_yaws: np.ndarray,
        uav_alive: np.ndarray,
        target_positions: np.ndarray,
        target_entropy: np.ndarray,
        target_known: np.ndarray,
        obstacle_centres: np.ndarray,
        obstacle_known: np.ndarray,
        uav_paths: Sequence[np.ndarray] = (),
        caption: str = "",
    ) -> Scene:
        return Scene(
            workspace_min=self.workspace_min,
            workspace_max=self.workspace_max,
            uav_positions=uav_positions,
            uav_yaws=uav_yaws,
            uav_alive=uav_alive,
            fov_radii=self.fov_radii(uav_positions),
            target_positions=target_positions,
            target_radii=self.target_radii,
            target_entropy=target_entropy,
            max_entropy=self.max_entropy,
            target_known=target_known,
            obstacles=self.obstacles(obstacle_centres, obstacle_known),
            uav_paths=list(uav_paths),
            caption=caption,
            uav_labels=self.uav_labels,
        )


def scene_from_world(
    statics: SceneStatics, world: Any, uav_paths: Sequence[np.ndarray] = (), caption: str = ""
) -> Scene:
    """The scene of a ``World`` as it is now."""
    q = world.configurations()
    return statics.scene(
        uav_positions=q[:, :3],
        uav_yaws=q[:, 3],
        uav_alive=world.alive(),
        target_positions=world.target_positions(),
        target_entropy=world.entropies(),
        target_known=world.target_known(),
        obstacle_centres=world.obstacle_positions(),
        obstacle_known=world.obstacle_known(),
        uav_paths=uav_paths,
        caption=caption,
    )


def scene_from_state(statics: SceneStatics, layout: Any, state: np.ndarray, caption: str = "") -> Scene:
    """The scene described by one global-state vector (``World.state()`` or one row of
    ``BatchWorld.state()``; ``layout`` is its `Layout`): positions
    are un-normalised from the workspace half-size, entropies from ``log2 K``."""
    state = np.asarray(state, dtype=float)
    centre = (statics.workspace_min + statics.workspace_max) / 2
    half = (statics.workspace_max - statics.workspace_min) / 2

    def field_rows(prefix: str, count: int, name: str) -> np.ndarray:
        return np.array([state[layout[f"{prefix}_{i}.{name}"].slice] for i in range(count)]).reshape(count, -1)

    r, t, o = len(statics.fov_specs), len(statics.target_radii), len(statics.obstacle_specs)
    yaw = field_rows("uav", r, "yaw")
    return statics.scene(
        uav_positions=centre + field_rows("uav", r, "position") * half,
        uav_yaws=np.arctan2(yaw[:, 0], yaw[:, 1]),
        uav_alive=field_rows("uav", r, "alive")[:, 0] > 0.5,
        target_positions=(centre + field_rows("target", t, "position") * half).reshape(t, 3),
        target_entropy=field_rows("target", t, "entropy")[:, 0] * statics.max_entropy,
        target_known=field_rows("target", t, "known")[:, 0] > 0.5,
        obstacle_centres=(centre + field_rows("obstacle", o, "position") * half).reshape(o, 3),
        obstacle_known=field_rows("obstacle", o, "known")[:, 0] > 0.5,
        caption=caption,
    )
