"""The leaderboard's upper bound on its headline (uav_info_env/benchmark/bound.py): hand-computed
cases (reach, tours, the knapsack), no policy's episode above it on a tiny suite or on the committed
board."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import uav_info_env as uie
from uav_info_env.benchmark import bound, bound_tour
from uav_info_env.benchmark.play import run_episode

# Two classes, a binary symmetric sensor (p(z = x) = 0.8), uniform priors (1 bit per target), a
# downward cone of depth 20 m and half-angle 0.5 rad, targets of radius 0.5 m on the ground (centre
# 0.5 m up) and a UAV 10 m up. Its sensor reaches a target from at most 0.5 + tan(0.5)·(h + 0.5) m
# away horizontally at height h above the centre, 0.5 + 20·tan(0.5) = 11.43 m from h = 19.5 m on.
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
SLOPE = math.tan(0.5)
# The cone's reach at 19.5 m above a centre 0.5 m up, and from there the way to the far target.
WIDEST = 0.5 + 20.0 * SLOPE


def h2(p: float) -> float:
    return -(p * math.log2(p) + (1 - p) * math.log2(1 - p))


def bound_of(text: str, budget: float) -> dict:
    ub = bound
    env = uie.parallel_env(scenario=uie.Scenario.from_toml(text), max_steps=50)
    try:
        return ub.episode_bound(env, 0, budget)
    finally:
        env.close()


def slanted(r: float, h: float) -> float:
    """The distance from (r, h) in the meridian plane to the cone region's slanted side
    r = 0.5 + tan(0.5)·(h + 0.5), from outside it."""
    return (r - 0.5 - SLOPE * (h + 0.5)) / math.hypot(1.0, SLOPE)


def test_one_uav_one_reading_by_hand() -> None:
    # The near target is 10 m away horizontally, 9.5 m below: slanted(10, 9.5) = 3.54 m from its
    # region; the far one (84.85 m away) is not in reach with a 10 m budget. One reading leaves
    # [0.8, 0.2] (either reading): 1 - H(0.8) = 0.2781 bits of 2.
    b = bound_of(HAND, 10.0)
    assert b["method"] == "exact tours"
    assert b["uavs_in_reach"] == [[0], []]
    assert b["initial_entropy_bits"] == pytest.approx(2.0)
    assert b["bound_bits"] == pytest.approx(1.0 - h2(0.8), abs=1e-12)
    assert b["budget_removed_pct"] == pytest.approx(100.0 * (1.0 - h2(0.8)) / 2.0, abs=1e-10)
    near = slanted(10.0, 9.5)
    assert bound_of(HAND, near - 0.01)["uavs_in_reach"] == [[], []]
    assert bound_of(HAND, near + 0.01)["uavs_in_reach"] == [[0], []]
    # The far target's region is nearest at its widest corner, 19.5 m above its centre: 10 m up
    # and hypot(60, 60) - 11.43 m across.
    distance = math.hypot(math.hypot(60.0, 60.0) - WIDEST, 10.0)
    assert bound_of(HAND, distance - 0.05)["uavs_in_reach"] == [[0], []]
    assert bound_of(HAND, distance + 0.05)["uavs_in_reach"] == [[0], [0]]
    # In reach alone is not enough: both targets need the near region first (3.54 m), then the
    # way between the two regions' widest rims, 78.10 - 2 x 11.43 = 55.25 m.
    tour = near + math.hypot(50.0, 60.0) - 2 * WIDEST
    assert tour < distance + 2.0  # (the far target alone is cheaper only a little)
    assert bound_of(HAND, tour - 0.05)["bound_bits"] == pytest.approx(1.0 - h2(0.8), abs=1e-12)
    assert bound_of(HAND, tour + 0.05)["bound_bits"] == pytest.approx(2.0 * (1.0 - h2(0.8)), abs=1e-12)


def test_one_target_by_hand() -> None:
    # The near target alone: one reading, 1 - H(0.8) of its 1 bit, once the budget covers the
    # 3.54 m into its region.
    text = HAND[: HAND.rindex("[[targets]]")]
    assert bound_of(text, 10.0)["budget_removed_pct"] == pytest.approx(100.0 * (1.0 - h2(0.8)), abs=1e-10)
    assert bound_of(text, 3.5)["budget_removed_pct"] == 0.0


def test_the_reading_region_by_hand() -> None:
    ub = bound
    cone = {"shape": "cone", "half_angle": 0.5, "range": 20.0}
    centre = np.array([0.0, 0.0, 0.5])
    # Straight above at 30.5 m: the cone's base (20 m down) must reach the ball's top (1 m up).
    assert ub.distance_to_reading_region(np.array([0.0, 0.0, 30.5]), centre, cone, 0.5) == pytest.approx(9.5)
    # ... unless the flight ceiling is 10 m above the centre: then 20 m down to it.
    assert ub.distance_to_reading_region(np.array([0.0, 0.0, 30.5]), centre, cone, 0.5, 10.5) == pytest.approx(20.0)
    # Below the target's bottom by 2 m: the cone points down, so 2 m up.
    assert ub.distance_to_reading_region(np.array([0.0, 0.0, -2.0]), centre, cone, 0.5) == pytest.approx(2.0)
    # 3 m too far out and 4 m too high: 5 m.
    start = np.array([WIDEST + 3.0, 0.0, 0.5 + 20.5 + 4.0])
    assert ub.distance_to_reading_region(start, centre, cone, 0.5) == pytest.approx(5.0)
    # At the target's height 5 m away: the cone is 0.5·tan(0.5) wide there, the slanted side nearest.
    assert ub.distance_to_reading_region(np.array([5.0, 0.0, 0.5]), centre, cone, 0.5) == pytest.approx(
        slanted(5.0, 0.0)
    )
    # A frustum (the cone through its far corners), 1.5 m out from its widest corner.
    frustum = {"shape": "frustum", "half_angle_x": 0.3, "half_angle_y": 0.4, "range": 10.0}
    across = 10.0 * math.hypot(math.tan(0.3), math.tan(0.4))
    start = np.array([across + 0.5 + 1.5, 0.0, 0.5 + 9.5])
    assert ub.distance_to_reading_region(start, centre, frustum, 0.5) == pytest.approx(1.5)
    # A ball FOV 2 m ahead of the body with radius 3 m.
    ball = {"shape": "ball", "radius": 3.0, "center": [2.0, 0.0, 0.0]}
    assert ub.distance_to_reading_region(np.array([10.0, 0.0, 0.5]), centre, ball, 0.5) == pytest.approx(4.5)


def test_two_uavs_and_the_tour_that_binds_by_hand() -> None:
    # A second UAV 2 m beside the first (8 m from the near target: slanted(8, 9.5) = 1.79 m). With
    # 2 x 40 m both reach both targets, but not both twice: each UAV's tour of both costs its way
    # into the near region plus 55.25 m, 115.8 m together. The best that fits: both read the near
    # target (two agreeing readings leave [16/17, 1/17]) and one of them the far one.
    text = HAND.replace(
        "[[targets]]",
        "[[uavs]]\nposition = [12.0, 10.0, 10.0]\n"
        'sensor = { kind = "table", matrix = [[0.8, 0.2], [0.2, 0.8]] }\n'
        'fov = { shape = "cone", half_angle = 0.5, range = 20.0 }\n[[targets]]',
        1,
    )
    b = bound_of(text, 40.0)
    assert b["uavs_in_reach"] == [[0, 1], [0, 1]]
    assert b["bound_bits"] == pytest.approx((1.0 - h2(16.0 / 17.0)) + (1.0 - h2(0.8)), abs=1e-12)
    # With 2 x 60 m both tours fit: two readings of each target.
    assert bound_of(text, 60.0)["bound_bits"] == pytest.approx(2.0 * (1.0 - h2(16.0 / 17.0)), abs=1e-12)
    # Re-measurement allowed: one UAV reads each target as often as it likes, so each can lose its
    # whole bit.
    assert bound_of("allow_remeasurement = true\n" + text, 40.0)["bound_bits"] == pytest.approx(2.0)


# Three UAVs (the knapsack, not the exact tours) with ball FOVs of radius 2 m 2 m apart along y,
# a near target 10 m ahead of the middle one and a far one 50 m ahead: every region is a ball of
# radius 2.5 m, so the legs are centre distances less 2.5 m (5 m between two regions).
KNAPSACK = "\n".join(
    ['name = "knapsack_by_hand"', "num_classes = 2", "max_steps = 50"]
    + [
        f"[[uavs]]\nposition = [10.0, {y}, 5.0]\n"
        'sensor = { kind = "table", matrix = [[0.8, 0.2], [0.2, 0.8]] }\n'
        'fov = { shape = "ball", radius = 2.0 }'
        for y in (10.0, 12.0, 14.0)
    ]
    + [f"[[targets]]\nposition = [{x}, 12.0, 5.0]\ntrue_class = 1" for x in (20.0, 60.0)]
)


def test_the_knapsack_binds_by_hand() -> None:
    # Charges: the near target 7.5 m (middle UAV) and sqrt(104) - 2.5 m (the others); the far one
    # 35 m for everyone (from the near region: 40 - 5 m, less than from any start). Values: one
    # reading a = 1 - H(0.8), two b = 1 - H(16/17), three the whole bit. Near target's envelope:
    # (15.20 m, b) then (+7.70 m, 1 - b); far target's (70 m, b) then (+35 m, 1 - b). With 3 x 15 m
    # the near target is bought whole (22.90 m) and the far one's first step in part with the
    # 22.10 m left. With 3 x 10 m a far reading alone (35 m) costs more than the budget: none.
    a, b = 1.0 - h2(0.8), 1.0 - h2(16.0 / 17.0)
    side = math.sqrt(104.0) - 2.5
    near_whole = 7.5 + 2 * side
    result = bound_of(KNAPSACK, 15.0)
    assert result["method"] == "knapsack"
    # (The regions are widened by 1e-6 m against the engine's contact tolerance: 1e-6 here.)
    assert result["bound_bits"] == pytest.approx(1.0 + (45.0 - near_whole) * b / 70.0, abs=1e-6)
    assert bound_of(KNAPSACK, 10.0)["bound_bits"] == pytest.approx(1.0, abs=1e-9)
    # With 3 x 5 m: 15 m, just short of the near target's first step (15.20 m); one reading's worth
    # a costs 7.5 m but lies under the envelope, so the step is bought in part.
    assert bound_of(KNAPSACK, 5.0)["bound_bits"] == pytest.approx(15.0 * b / (7.5 + side), abs=1e-6)
    assert a < 7.5 * b / (7.5 + side)  # the single reading is indeed under the envelope


def test_the_knapsack_relaxation_by_hand() -> None:
    ub = bound_tour
    # A free option is taken first; an option under the chord is dropped; a costlier one worth
    # no more is never chosen.
    assert ub.concave_steps([(0.0, 1.0), (2.0, 3.0), (2.0, 2.0), (3.0, 3.5), (5.0, 10.0), (6.0, 9.0)]) == [
        (0.0, 1.0),
        (5.0, 9.0),
    ]
    # Steepest first, the last step in part: 1 (free) + 2 (slope 2) + 2/4 of 5.
    assert ub.knapsack_bound([[(1.0, 2.0)], [(0.0, 1.0)], [(3.0, 1.0), (4.0, 5.0)]], 3.0) == pytest.approx(5.5)
    # Held-Karp against every order by hand: 0 then 1 then 2 costs 1 + 2 + 3.
    legs = np.array([[math.inf, 2.0, 10.0], [2.0, math.inf, 3.0], [10.0, 3.0, math.inf]])
    assert list(ub.shortest_tours([1.0, 5.0, 50.0], legs)) == [0.0, 1.0, 5.0, 3.0, 50.0, 11.0, 8.0, 6.0]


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


BOARD = Path(__file__).resolve().parents[2] / "results" / "leaderboard" / "leaderboard.json"


def episodes_above(episodes: dict[str, list[dict]], bounds: dict[tuple[str, int], float]) -> list[tuple]:
    """Every (row, entry, seed) whose headline exceeds its pair's bound (1e-9 points of rounding)."""
    return [
        (name, e["entry"], e["seed"])
        for name, row in episodes.items()
        for e in row
        if e["budget_removed_pct"] > bounds[(e["entry"], e["seed"])] + 1e-9
    ]


def test_the_committed_board_is_never_above_its_bound() -> None:
    report = json.loads(BOARD.read_text())
    upper = report["upper_bound"]
    assert upper["version"] == bound.BOUND_VERSION
    bounds = {(b["entry"], b["seed"]): b["budget_removed_pct"] for b in upper["episodes"]}
    played = {(e["entry"], e["seed"]) for row in report["episodes"].values() for e in row}
    assert played <= set(bounds) and len(bounds) == 320
    assert episodes_above(report["episodes"], bounds) == []
    # Not vacuous: one episode inflated past its bound, or one bound shrunk below an episode, is caught.
    name, episodes = next(iter(report["episodes"].items()))
    first = episodes[0]
    pair = (first["entry"], first["seed"])
    inflated = dict(report["episodes"], **{name: [dict(first, budget_removed_pct=bounds[pair] + 0.01), *episodes[1:]]})
    assert episodes_above(inflated, bounds) == [(name, *pair)]
    best = max(
        e["budget_removed_pct"] for row in report["episodes"].values() for e in row if (e["entry"], e["seed"]) == pair
    )
    assert episodes_above(report["episodes"], {**bounds, pair: best - 0.01})


@pytest.mark.slow
def test_the_committed_bounds_are_this_argument() -> None:
    # The board's bound section is what episode_bound computes now (the first two seeds of every entry).
    from uav_info_env.suite import entry_budgets, layout_seed, load_suite, scenario_of

    stored = {(b["entry"], b["seed"]): b for b in json.loads(BOARD.read_text())["upper_bound"]["episodes"]}
    for entry in load_suite("v2")["entries"]:
        for seed in entry["seeds"][:2]:
            env = uie.parallel_env(scenario=scenario_of(entry, layout_seed(entry, seed)), max_steps=entry["max_steps"])
            fresh = bound.episode_bound(env, seed, entry_budgets(entry)[0])
            env.close()
            assert fresh["bound_bits"] == pytest.approx(stored[(entry["name"], seed)]["bound_bits"], abs=1e-9)
            assert fresh["method"] == stored[(entry["name"], seed)]["method"]
            assert fresh["mean_bound_bits"] == pytest.approx(stored[(entry["name"], seed)]["mean_bound_bits"], abs=1e-9)
