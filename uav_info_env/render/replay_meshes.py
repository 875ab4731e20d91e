"""Triangle meshes of the 3-D replay's solids, each in its own frame (boxes, vertical prisms,
spheres; the scenario's obstacle shapes and FOV volumes), placed by position and yaw and merged
into one mesh per trace."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .scene import half_height

CIRCLE_SEGMENTS = 16


def box_mesh(half: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (8, 3) and triangles (12, 3) of a box centred on the origin."""
    hx, hy, hz = half
    vertices = np.array([[sx * hx, sy * hy, sz * hz] for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)], float)
    faces = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],  # bottom, top
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],  # -y, +y
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],  # -x, +x
        ]
    )
    return vertices, faces


def prism_mesh(radius: float, half: float, segments: int = CIRCLE_SEGMENTS) -> tuple[np.ndarray, np.ndarray]:
    """A vertical cylinder (a ``segments``-gon prism) centred on the origin."""
    angles = np.linspace(0, 2 * math.pi, segments, endpoint=False)
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    vertices = np.vstack(
        [np.c_[ring, np.full(segments, -half)], np.c_[ring, np.full(segments, half)], [[0, 0, -half], [0, 0, half]]]
    )
    faces = []
    for k in range(segments):
        n = (k + 1) % segments
        faces += [[k, n, segments + n], [k, segments + n, segments + k]]
        faces += [[2 * segments, n, k], [2 * segments + 1, segments + k, segments + n]]
    return vertices, np.array(faces)


def sphere_mesh(radius: float, rings: int = 6, segments: int = 12) -> tuple[np.ndarray, np.ndarray]:
    vertices = []
    for a in np.linspace(0, math.pi, rings + 1):
        for b in np.linspace(0, 2 * math.pi, segments, endpoint=False):
            vertices.append(
                [radius * math.sin(a) * math.cos(b), radius * math.sin(a) * math.sin(b), radius * math.cos(a)]
            )
    faces = []
    for i in range(rings):
        for k in range(segments):
            a, b = i * segments + k, i * segments + (k + 1) % segments
            faces += [[a, b, b + segments], [a, b + segments, a + segments]]
    return np.array(vertices), np.array(faces)


def shape_mesh(shape: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """A solid shape of the scenario schema as a triangle mesh in its own frame."""
    kind = shape.get("kind")
    if kind == "cuboid":
        return box_mesh(tuple(shape["half_extents"]))
    if kind == "wall":
        return box_mesh((shape["length"] / 2, shape["thickness"] / 2, shape["height"] / 2))
    if kind in ("cylinder", "capsule"):
        return prism_mesh(float(shape["radius"]), half_height(shape))
    return sphere_mesh(float(shape.get("radius", 0.5)))


def fov_mesh(fov: dict[str, Any], altitude: float) -> tuple[np.ndarray, np.ndarray]:
    """A FOV volume in the UAV's yaw frame (origin at the sensor), cut at the ground ``altitude``
    metres below it."""
    shape = fov.get("shape")
    if shape in ("cone", "frustum"):
        depth = max(min(fov["range"], altitude), 1e-3)
        near = min(float(fov.get("near", 0.0)), depth)
        if shape == "cone":
            angles = np.linspace(0, 2 * math.pi, CIRCLE_SEGMENTS, endpoint=False)
            radius = depth * math.tan(fov["half_angle"])
            base = np.c_[radius * np.cos(angles), radius * np.sin(angles), np.full(CIRCLE_SEGMENTS, -depth)]
            vertices = np.vstack([[[0.0, 0.0, 0.0]], base])
            cone = [[0, 1 + k, 1 + (k + 1) % CIRCLE_SEGMENTS] for k in range(CIRCLE_SEGMENTS)]
            return vertices, np.array(cone)
        tx, ty = math.tan(fov["half_angle_x"]), math.tan(fov["half_angle_y"])
        vertices = np.array([[sx * d * tx, sy * d * ty, -d] for d in (near, depth) for sy in (-1, 1) for sx in (-1, 1)])
        _, faces = box_mesh((1, 1, 1))
        return vertices, faces
    if shape == "ball":
        vertices, faces = sphere_mesh(float(fov["radius"]))
        return vertices + np.asarray(fov.get("center", [0, 0, 0]), float), faces
    if shape == "box":
        vertices, faces = box_mesh(tuple(fov["half_extents"]))
        return vertices + np.asarray(fov.get("center", [0, 0, 0]), float), faces
    return np.zeros((3, 3)), np.array([[0, 1, 2]])


def place(vertices: np.ndarray, position: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return vertices @ rotation.T + np.asarray(position, float)


def merge(meshes: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One vertex and face array for several meshes, and each face's mesh index."""
    vertices, faces, owner, offset = [], [], [], 0
    for index, (v, f) in enumerate(meshes):
        vertices.append(v)
        faces.append(f + offset)
        owner.append(np.full(len(f), index))
        offset += len(v)
    if not meshes:
        return np.zeros((0, 3)), np.zeros((0, 3), int), np.zeros(0, int)
    return np.vstack(vertices), np.vstack(faces), np.concatenate(owner)
