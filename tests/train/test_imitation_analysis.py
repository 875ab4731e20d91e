"""The analysis scripts of the imitation runs: the flight-read goal of teammate_goals.py and the
per-entry pairs of paired_by_entry.py, against hand-built cases and the leaderboard's own pairing."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "results" / "analyses"))

import paired_by_entry  # noqa: E402
import teammate_goals  # noqa: E402


class FakeWorld:
    """Just what `heading_targets` reads: UAV configurations and rates, targets and entropies."""

    def __init__(self, q, rates, targets, entropies):
        self.q, self.rates = np.asarray(q, float), np.asarray(rates, float)
        self.targets, self.h = np.asarray(targets, float), np.asarray(entropies, float)

    def configurations(self):
        return self.q

    def configuration_rates(self):
        return self.rates

    def target_positions(self):
        return self.targets

    def entropies(self):
        return self.h


def test_heading_target_is_the_nearest_open_target_ahead():
    targets = [
        [10.0, 0.0, 0.0],  # 0: ahead, open, 10 m
        [5.0, 0.0, 0.0],  # 1: ahead and nearer, but resolved
        [10.0, 5.0, 0.0],  # 2: 26.6 degrees off the velocity
        [40.0, 0.0, 0.0],  # 3: ahead, open, beyond 30 m
        [20.0, 1.0, 0.0],  # 4: ahead (2.9 degrees), open, farther than 0
    ]
    entropies = [8.0, 0.1, 8.0, 8.0, 8.0]
    q = [[0.0, 0.0, 10.0, 0.0], [30.0, 0.0, 10.0, 0.0], [0.0, 0.0, 10.0, 0.0], [5.0, 5.0, 10.0, 0.0]]
    rates = [
        [1.0, 0.0, 0.0, 0.0],  # heads +x: target 0
        [-2.0, 0.0, 0.0, 0.0],  # heads -x from x = 30: target 4 (10 m) before 0 (20 m)
        [0.3, 0.0, 0.0, 0.0],  # too slow to head anywhere
        [1.0, 0.0, 0.0, 0.0],  # not moving in the mask below
    ]
    world = FakeWorld(q, rates, targets, entropies)
    goals = teammate_goals.heading_targets(world, np.array([True, True, True, False]))
    assert goals.tolist() == [0, 4, -1, -1]
    # The bearing limit: a UAV aimed 20 degrees off target 0 heads for nothing.
    angle = math.radians(20.0)
    world = FakeWorld([q[0]], [[math.cos(angle), math.sin(angle), 0, 0]], targets[:1], entropies[:1])
    assert teammate_goals.heading_targets(world, np.array([True])).tolist() == [-1]


def test_pairs_by_entry_match_the_leaderboards_pairing():
    episodes = json.loads((ROOT / "results" / "leaderboard" / "leaderboard.json").read_text())["episodes"]
    a, b = "ppo:dagger_velocity_entity_r4_s2", "greedy"
    per_entry = paired_by_entry.pairs(episodes, a, b, "budget_removed_pct")
    diffs = [x - y for values in per_entry.values() for x, y in values]
    from uav_info_env.benchmark.board import paired_difference

    reference = paired_difference(episodes[a], episodes[b])
    assert len(diffs) == reference["ahead"] + reference["tied"] + reference["behind"] == 320
    assert math.isclose(float(np.mean(diffs)), reference["difference"][0], rel_tol=1e-12)
    assert sum(d > 0 for d in diffs) == reference["ahead"]
    # Pairs are by (entry, seed): each entry's 20 seeds, whatever the episode order.
    assert all(len(v) == 20 for v in per_entry.values()) and len(per_entry) == 16
