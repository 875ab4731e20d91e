"""``World.target_views``: what a UAV sees of each target, against numpy references of the FOV
cone and of the line of sight past vertical cylinders and boxes, and against what the step measures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hidden_target_world import HIDDEN_TARGET_WORLD

import uav_info_env as u
from uav_info_env._core import World, generate_scenario


def segment_point_distance_2d(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> float:
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(a + t * ab - p))


def cone_distance(apex: np.ndarray, half_angle: float, depth: float, point: np.ndarray) -> float:
    """Distance from ``point`` to the solid downward cone: in the meridian half-plane, the point
    (horizontal offset, depth below the apex) against the triangle apex-rim-axis."""
    radial = float(np.hypot(*(point[:2] - apex[:2])))
    down = float(apex[2] - point[2])
    if 0.0 <= down <= depth and radial <= down * math.tan(half_angle):
        return 0.0
    q = np.array([radial, down])
    rim = np.array([depth * math.tan(half_angle), depth])
    side = segment_point_distance_2d(np.zeros(2), rim, q)
    base = segment_point_distance_2d(np.array([0.0, depth]), rim, q)
    return min(side, base)


def segment_hits_cylinder(p: np.ndarray, q: np.ndarray, centre: np.ndarray, radius: float, half_height: float) -> bool:
    """Whether the segment p→q meets the solid vertical cylinder (closed form: the parameter
    interval inside the circle, intersected with the one inside the height)."""
    d = q - p
    f = p[:2] - centre[:2]
    a, b, c = d[:2] @ d[:2], 2 * f @ d[:2], f @ f - radius**2
    if a < 1e-12:
        if c > 0:
            return False
        lo, hi = 0.0, 1.0
    else:
        disc = b * b - 4 * a * c
        if disc < 0:
            return False
        lo, hi = (-b - math.sqrt(disc)) / (2 * a), (-b + math.sqrt(disc)) / (2 * a)
    z0, z1 = centre[2] - half_height, centre[2] + half_height
    if abs(d[2]) < 1e-12:
        if not z0 <= p[2] <= z1:
            return False
    else:
        t0, t1 = sorted(((z0 - p[2]) / d[2], (z1 - p[2]) / d[2]))
        lo, hi = max(lo, t0), min(hi, t1)
    return max(lo, 0.0) <= min(hi, 1.0)


def segment_hits_box(p: np.ndarray, q: np.ndarray, centre: np.ndarray, half: np.ndarray, yaw: float) -> bool:
    """Whether the segment p→q meets the solid box turned by ``yaw`` about z (the slab test in
    the box's frame)."""
    c, s = math.cos(-yaw), math.sin(-yaw)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    a, d = turn @ (p - centre), turn @ (q - p)
    lo, hi = 0.0, 1.0
    for k in range(3):
        if abs(d[k]) < 1e-12:
            if abs(a[k]) > half[k]:
                return False
            continue
        t0, t1 = sorted(((-half[k] - a[k]) / d[k], (half[k] - a[k]) / d[k]))
        lo, hi = max(lo, t0), min(hi, t1)
    return lo <= hi


def hides(p: np.ndarray, q: np.ndarray, obstacle: dict) -> bool:
    centre, shape = np.array(obstacle["position"]), obstacle["shape"]
    if shape["kind"] == "cylinder":
        return segment_hits_cylinder(p, q, centre, shape["radius"], shape["half_height"])
    assert shape["kind"] == "cuboid", shape
    return segment_hits_box(p, q, centre, np.array(shape["half_extents"]), obstacle["yaw"])


def cluttered(seed: int) -> u.Scenario:
    return generate_scenario(
        num_uavs=3,
        num_targets=6,
        num_static_obstacles=0,
        target_clutter=3,
        clutter_distance=[4.0, 12.0],
        obstacle_half_width=[1.0, 2.5],
        num_moving_obstacles=0,
        workspace_size=[60.0, 60.0, 25.0],
        obstacle_height=[25.0, 25.0],
        seed=seed,
        start_spread=10.0,
    )


def over_targets(scenario: u.Scenario, rng: np.random.Generator) -> u.Scenario | None:
    """``scenario`` with each UAV starting near and above a target (so that some targets are in
    view and some of those hidden), or None where a start falls inside an obstacle."""
    spec = scenario.to_dict()
    uavs = spec["uavs"]
    for j, uav in enumerate(uavs):
        x, y, _ = spec["targets"][j % len(spec["targets"])]["position"]
        bearing, offset = rng.uniform(0, 2 * math.pi), rng.uniform(2.0, 8.0)
        uav.pop("start_region")  # start where placed
        uav["position"] = [x + offset * math.cos(bearing), y + offset * math.sin(bearing), rng.uniform(12.0, 22.0)]
    try:
        return scenario.replace({"uavs": uavs})
    except u.ScenarioError:
        return None


def test_views_match_numpy_references_along_random_flights() -> None:
    blocked = clear = checked = 0
    rng = np.random.default_rng(0)
    for seed in range(12):
        scenario = over_targets(cluttered(seed), rng)
        if scenario is None:
            continue
        spec = scenario.to_dict()
        fov = spec["uavs"][0]["fov"]
        assert fov["shape"] == "cone"
        obstacles = spec["obstacles"]
        assert {o["shape"]["kind"] for o in obstacles} == {"cylinder", "cuboid"}
        world = World(scenario)
        world.reset(seed)
        targets = world.target_positions()
        radii = [t["shape"]["radius"] for t in spec["targets"]]
        for _ in range(20):
            if world.terminated or world.truncated:
                break
            positions = world.configurations()[:, :3]
            for j in range(world.num_uavs):
                views, sight = world.target_views(j)
                for t, target in enumerate(targets):
                    hidden = any(hides(positions[j], target, o) for o in obstacles)
                    assert sight[t] == (not hidden), (seed, j, t)
                    gap = cone_distance(positions[j], fov["half_angle"], fov["range"], target) - radii[t]
                    if abs(gap) > 1e-3:  # GJK's tolerance at the boundary
                        assert views[t] == (gap < 0), (seed, j, t, gap)
                        checked += 1
                    blocked += int(views[t] and not sight[t])
                    clear += int(views[t] and sight[t])
            world.step(rng.uniform(-1.0, 1.0, size=(world.num_uavs, 4)))
    # The flights met hidden and visible targets in view, so both outcomes were compared.
    assert blocked > 0 and clear > 0 and checked > 1000, (blocked, clear, checked)


def test_a_target_in_view_is_measured_only_with_a_clear_line_of_sight() -> None:
    world = World(u.Scenario.from_toml(HIDDEN_TARGET_WORLD))
    world.reset(0)
    views, sight = world.target_views(0)
    assert views.tolist() == [True, True] and sight.tolist() == [True, False]
    assert views.dtype == np.bool_ and views.shape == (world.num_targets,)
    world.step(np.zeros((1, 4)))
    assert world.measured_by()[0].tolist() == [True, False]


def test_a_bad_uav_index_raises_and_changes_nothing() -> None:
    world = World(cluttered(0))
    world.reset(0)
    before = world.snapshot()
    with pytest.raises(u.ParameterError, match="uav: index 3"):
        world.target_views(3)
    with pytest.raises(OverflowError):
        world.target_views(-1)
    assert world.snapshot() == before
