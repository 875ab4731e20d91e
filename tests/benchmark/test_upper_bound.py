"""The leaderboard's upper bound on its headline (baselines/upper_bound.py): hand-computed cases,
and no policy's episode above it on any (entry, seed) of a tiny suite."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import uav_info_env as uie
from uav_info_env.benchmark import bound
from uav_info_env.benchmark.play import run_episode

# Two classes, a binary symmetric sensor (p(z = x) = 0.8), uniform priors (1 bit per target), a
# downward cone of depth 20 m and half-angle 0.5 rad (20 tan 0.5 = 10.93 m wide at its base),
# targets of radius 0.5 m: a UAV at the targets' height reads a target within a team budget B only
# from a start within B + 11.43 m of it horizontally.
HAND = """
name = "bound_by_hand"
num_classes = 2
max_steps = 50
[[uavs]]
position = [10.0, 10.0, 10.0]
sensor = { kind = "table", matrix = [[0.8, 0.2], [0.2, 0.8]] }
fov = { shape = "cone", half_angle = 0.5, range = 20.0 }
[[targets]]
position = [20.0, 10.0, 0.5]
true_class = 1
[[targets]]
position = [70.0, 70.0, 0.5]
true_class = 1
"""


def h2(p: float) -> float:
    return -(p * math.log2(p) + (1 - p) * math.log2(1 - p))


def bound_of(text: str, budget: float) -> dict:
    ub = bound
    env = uie.parallel_env(scenario=uie.Scenario.from_toml(text), max_steps=50)
    try:
        return ub.episode_bound(env, 0, budget)
    finally:
        env.close()


def test_one_uav_one_reading_by_hand() -> None:
    # The near target (11.5 m from the start) is in reach, the far one (84.3 m) is not with a
    # 10 m budget. One reading leaves [0.8, 0.2] (either reading): 1 - H(0.8) = 0.2781 bits of 2.
    b = bound_of(HAND, 10.0)
    assert b["uavs_in_reach"] == [[0], []]
    assert b["initial_entropy_bits"] == pytest.approx(2.0)
    assert b["bound_bits"] == pytest.approx(1.0 - h2(0.8), abs=1e-12)
    assert b["budget_removed_pct"] == pytest.approx(100.0 * (1.0 - h2(0.8)) / 2.0, abs=1e-10)
    # The far target is hypot(60, 60) = 84.85 m away horizontally: in reach from 73.43 m on.
    distance = math.hypot(60.0, 60.0) - 20.0 * math.tan(0.5) - 0.5
    assert bound_of(HAND, distance - 0.05)["uavs_in_reach"] == [[0], []]
    assert bound_of(HAND, distance + 0.05)["uavs_in_reach"] == [[0], [0]]


def test_the_reading_region_by_hand() -> None:
    ub = bound
    cone = {"shape": "cone", "half_angle": 0.5, "range": 20.0}
    centre = np.array([0.0, 0.0, 0.5])
    # Straight above at 30.5 m: the cone's base (20 m down) must reach the ball's top (1 m up).
    assert ub.distance_to_reading_region(np.array([0.0, 0.0, 30.5]), centre, cone, 0.5) == pytest.approx(9.5)
    # Below the target's bottom by 2 m: the cone points down, so 2 m up.
    assert ub.distance_to_reading_region(np.array([0.0, 0.0, -2.0]), centre, cone, 0.5) == pytest.approx(2.0)
    # 3 m too far out and 4 m too high: 5 m.
    start = np.array([20.0 * math.tan(0.5) + 0.5 + 3.0, 0.0, 0.5 + 20.5 + 4.0])
    assert ub.distance_to_reading_region(start, centre, cone, 0.5) == pytest.approx(5.0)
    # A frustum's far corner; a ball FOV 2 m ahead of the body with radius 3 m.
    frustum = {"shape": "frustum", "half_angle_x": 0.3, "half_angle_y": 0.4, "range": 10.0}
    across = 10.0 * math.hypot(math.tan(0.3), math.tan(0.4))
    assert ub.distance_to_reading_region(np.array([across + 1.5, 0.0, 5.0]), centre, frustum, 0.5) == pytest.approx(1.0)
    ball = {"shape": "ball", "radius": 3.0, "center": [2.0, 0.0, 0.0]}
    assert ub.distance_to_reading_region(np.array([10.0, 0.0, 0.5]), centre, ball, 0.5) == pytest.approx(4.5)


def test_two_uavs_read_a_target_twice_by_hand() -> None:
    # A second UAV beside the first: two agreeing readings leave [16/17, 1/17] on the near
    # target; the far target is now in reach of both (team budget 2 x 40 m): the same.
    text = HAND.replace(
        "[[targets]]",
        "[[uavs]]\nposition = [12.0, 10.0, 10.0]\n"
        'sensor = { kind = "table", matrix = [[0.8, 0.2], [0.2, 0.8]] }\n'
        'fov = { shape = "cone", half_angle = 0.5, range = 20.0 }\n[[targets]]',
        1,
    )
    b = bound_of(text, 40.0)
    assert b["uavs_in_reach"] == [[0, 1], [0, 1]]
    assert b["bound_bits"] == pytest.approx(2.0 * (1.0 - h2(16.0 / 17.0)), abs=1e-12)
    # Re-measurement allowed: each target can lose its whole bit.
    assert bound_of("allow_remeasurement = true\n" + text, 40.0)["bound_bits"] == pytest.approx(2.0)


def test_readings_impossible_under_the_true_class_do_not_count() -> None:
    # Three classes; reading 3 is certain of class 3 but impossible under class 1, the true class.
    # Readings 1 and 2 (p(z | x) = 0.5, 0.5, 0 for x = 1, 2, 3) leave [0.5, 0.5, 0] on a uniform
    # prior: the target loses at most log2(3) - 1 bits.
    text = HAND.replace("num_classes = 2", "num_classes = 3").replace(
        "[[0.8, 0.2], [0.2, 0.8]]", "[[0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.0, 0.0, 1.0]]"
    )
    b = bound_of(text, 10.0)
    assert b["bound_bits"] == pytest.approx(math.log2(3) - 1.0, abs=1e-12)
    # With class 3 true, reading 3 is possible and removes the whole log2(3).
    b = bound_of(text.replace("true_class = 1\n[[targets]]", "true_class = 3\n[[targets]]", 1), 10.0)
    assert b["bound_bits"] == pytest.approx(math.log2(3), abs=1e-12)


def test_the_two_reading_minimum_is_the_exhaustive_one() -> None:
    # Against a direct enumeration over every pair of readings (numpy, small random sensors).
    ub = bound
    rng = np.random.default_rng(3)
    for _ in range(5):
        k = 5
        prior = rng.dirichlet(np.ones(k))
        a, b = rng.dirichlet(np.ones(4), size=k), rng.dirichlet(np.ones(6), size=k)
        best = min(
            -sum(q * math.log2(q) for q in post if q > 0)
            for za in range(4)
            for zb in range(6)
            for post in [prior * a[:, za] * b[:, zb] / np.sum(prior * a[:, za] * b[:, zb])]
        )
        assert ub.min_entropy_two(prior, a, b, true_class=2) == pytest.approx(best, abs=1e-12)


@pytest.mark.slow
def test_no_policy_beats_the_bound_on_a_tiny_suite(tmp_path) -> None:
    # One UAV (paper_single) and two UAVs (paper_heterogeneous, procedural_2uav): entries where
    # the bound is below 100 %, so the check is not vacuous.
    from uav_info_env import benchmark

    policies = ["random", "greedy", "apf_paper", "apf_plus", "informative_greedy", "privileged_routing"]
    board = benchmark.evaluate(
        policies, entries="paper_single,paper_heterogeneous,procedural_2uav", seeds="0-1", max_steps=600
    )
    bounds = board.bounds()
    assert len(bounds) == 6
    assert all(b["budget_removed_pct"] < 100.0 for b in bounds)
    assert board.above_the_bound() == {name: [] for name in policies}
    best = max(e["budget_removed_pct"] for episodes in board.results.values() for e in episodes)
    assert best > 0.0


FOVS = [
    'fov = { shape = "cone", half_angle = 0.6, range = 8.0 }',
    'fov = { shape = "ball", radius = 4.0, center = [1.0, 0.0, -2.0] }',
    'fov = { shape = "box", half_extents = [2.0, 3.0, 4.0], center = [0.0, 0.0, -3.0] }',
    'fov = { shape = "frustum", half_angle_x = 0.4, half_angle_y = 0.2, near = 1.0, range = 9.0 }',
]
SHAPES = [
    '{ kind = "ball", radius = 0.5 }',
    '{ kind = "cuboid", half_extents = [1.0, 0.5, 0.5] }',
    '{ kind = "cylinder", radius = 0.8, half_height = 0.5 }',
]


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(
    uavs=st.lists(
        st.tuples(st.floats(5.0, 35.0), st.floats(5.0, 35.0), st.floats(2.0, 12.0), st.sampled_from(FOVS)),
        min_size=1,
        max_size=3,
    ),
    targets=st.lists(
        st.tuples(st.floats(2.0, 38.0), st.floats(2.0, 38.0), st.sampled_from(SHAPES)), min_size=1, max_size=4
    ),
    sensors=st.lists(st.lists(st.floats(0.05, 1.0), min_size=3, max_size=3), min_size=3, max_size=3),
    budget=st.floats(1.0, 40.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_random_worlds_never_exceed_their_bound(uavs, targets, sensors, budget, seed) -> None:
    """Random small worlds (FOV shapes, target shapes, 3-class table sensors, starts and budgets):
    the bound lies in [0, 100] %, grows with the budget, and neither a random nor a greedy episode
    goes above it."""
    # Each row leans to its own class, so every sensor is informative (a world whose sensors
    # all carry no information is over at its reset).
    rows = [
        [(v + (1.0 if i == j else 0.0)) / (sum(row) + 1.0) for j, v in enumerate(row)] for i, row in enumerate(sensors)
    ]
    text = [
        "num_classes = 3",
        "max_steps = 150",
        "dwell_time = 0.2",
        "workspace = { min = [0.0, 0.0, 0.0], max = [40.0, 40.0, 15.0] }",
    ]
    for x, y, z, fov in uavs:
        text += ["[[uavs]]", f"position = [{x}, {y}, {z}]", f'sensor = {{ kind = "table", matrix = {rows} }}', fov]
    for x, y, shape in targets:
        text += ["[[targets]]", f"position = [{x}, {y}, 1.0]", f"shape = {shape}"]
    try:
        scenario = uie.Scenario.from_toml("\n".join(text))
    except uie.ScenarioError:
        assume(False)  # UAVs or targets that overlap

    bounds = []
    for b in (budget, 2 * budget):
        env = uie.parallel_env(scenario=scenario)
        bounds.append(bound.episode_bound(env, seed, b))
        env.close()
    low, high = (b["budget_removed_pct"] for b in bounds)
    assert 0.0 <= low <= high + 1e-9 <= 100.0 + 1e-9
    for policy in (uie.RandomPolicy, uie.GreedyPolicy):
        env = uie.parallel_env(scenario=scenario)
        episode = run_episode(env, policy(env), seed, distance_budget=budget)
        env.close()
        assert episode["budget_removed_pct"] <= low + 1e-9
