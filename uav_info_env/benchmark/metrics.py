"""What one episode scores: `EpisodeTracker` follows a ParallelEnv step by step and gives the
episode's metrics (the benchmark docs define each and say why it is there).

The headline, `HEADLINE`, is the entropy removed by the time the team has flown the entry's
distance budget per UAV, as % of the episode's initial entropy.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

__all__ = ["COLLISION_KINDS", "CURVE_DISTANCES", "ENTRY_METRICS", "EpisodeTracker", "HEADLINE", "METRICS"]

METRICS = [
    ("budget_removed_pct", "removed within budget (% of initial)"),
    ("bits_per_100m_budget", "bits / 100 m (budget)"),
    ("removed_by_t_pct", "removed by T (% of initial)"),
    ("entropy_auc_pct", "area under removed-vs-time (%)"),
    ("time_to_half_s", "time to 50 % of initial (s)"),
    ("distance_to_half_m", "distance to 50 % of initial (m)"),
    ("entropy_removed_bits", "entropy removed (bits)"),
    ("entropy_removed_pct", "entropy removed (%)"),
    ("accuracy", "accuracy"),
    ("log_loss_bits", "log-loss of the true class (bits)"),
    ("distance_m", "distance (m)"),
    ("collisions", "collisions"),
    ("episode_return", "return"),
]
HEADLINE = "budget_removed_pct"
# The per-entry table's columns: the task's headline numbers.
ENTRY_METRICS = [
    ("budget_removed_pct", "removed within budget (% of initial)"),
    ("accuracy", "accuracy"),
    ("collisions", "collisions"),
]
# Collisions by what was hit (the ``with`` of a collision event; fixed and moving obstacles apart).
COLLISION_KINDS = ("fixed_obstacle", "moving_obstacle", "uav", "ground", "out_of_bounds", "diverged")
# Distances flown per UAV (m) at which each episode's entropy removed is recorded (the curves).
CURVE_DISTANCES = [float(d) for d in range(0, 401, 20)]
HALF = 0.5  # the "X %" of time / distance to X % of the initial entropy


def removed_within(trace: list[tuple[float, float]], budget: float) -> float:
    """The entropy removed (bits) by the last step at which the distance flown was still within
    ``budget`` (m); ``trace`` holds (distance flown, entropy removed) per step, from (0, 0)."""
    return max(removed for distance, removed in trace if distance <= budget)


def first_reaching(trace: list[tuple[float, float, float]], goal: float, column: int) -> float:
    """The time (``column`` 0) or team distance (1) of the first step whose entropy is at most
    ``goal``; NaN when no step reaches it."""
    return next((row[column] for row in trace if row[2] <= goal + 1e-12), math.nan)


def removed_area(pct: list[float], max_steps: int) -> float:
    """The area under removed-vs-time as a mean (%): ``pct`` is the % of the initial entropy
    removed after each step (``pct[0]`` at the reset), held at its last value from the episode's
    end to the step limit ``max_steps`` (an episode that ends early keeps what it removed)."""
    steps = max(max_steps, len(pct) - 1, 1)
    return (sum(pct[1:]) + pct[-1] * (steps - (len(pct) - 1))) / steps


def collision_kind(event: dict[str, Any], moving: set[int]) -> str:
    """What a collision event hit, one of :data:`COLLISION_KINDS`."""
    if event["with"] == "obstacle":
        return "moving_obstacle" if event["index"] in moving else "fixed_obstacle"
    return str(event["with"])


class EpisodeTracker:
    """The metrics of one episode of a ParallelEnv: made right after ``env.reset``, told of every
    step with `step` (the rewards it returned), asked for the totals with `finish`.
    ``distance_budget`` is in m per UAV, ``time_budget`` (the T of "removed by T") in s."""

    def __init__(self, env: Any, distance_budget: float, time_budget: float) -> None:
        self.env = env
        self.distance_budget, self.time_budget = distance_budget, time_budget
        start = env.metrics()
        self.h0 = start["global_entropy"]
        self.spec = env.world.scenario.to_dict()
        obstacles = self.spec.get("obstacles", [])
        self.moving = {i for i, o in enumerate(obstacles) if o.get("motion", {}).get("kind", "static") != "static"}
        self.collisions = dict.fromkeys(COLLISION_KINDS, 0)
        # Sec. V-A: a target read by a sensor model cannot be made more certain by that model
        # again; a reading of a (sensor model, target) pair the team already has is a repeat.
        self.sensors = [json.dumps(u["sensor"], sort_keys=True) for u in self.spec["uavs"]]
        self.read: set[tuple[str, int]] = set()
        self.repeats = 0
        self.trace = [(0.0, 0.0, self.h0)]  # (time, team distance, global entropy)
        self.episode_return = 0.0

    def step(self, rewards: dict[str, float]) -> None:
        """Records the step the env has just made (``rewards``: what it returned)."""
        env = self.env
        self.episode_return += float(sum(rewards.values()))
        # A UAV-UAV collision is listed for both UAVs: count each event once.
        events = {id(e): e for agent_events in env.last_events.values() for e in agent_events}
        readings = []
        for e in events.values():
            if e["type"] == "collision":
                self.collisions[collision_kind(e, self.moving)] += 1
            elif e["type"] == "measurement":
                readings.append(e)
        for e in sorted(readings, key=lambda e: e["substep"]):
            key = (self.sensors[e["uav"]], e["target"])
            self.repeats += key in self.read
            self.read.add(key)
        world = env.world
        self.trace.append((world.time, float(np.sum(env.metrics()["distance_per_uav"])), world.total_entropy))

    def finish(self, local_minima_per_uav: float = math.nan) -> dict[str, Any]:
        """The episode's metrics (``local_minima_per_uav``: the APF planner's local-minimum
        detections per UAV, NaN for other policies)."""
        env, h0, trace = self.env, self.h0, self.trace
        world = env.world
        end = env.metrics()
        removed = h0 - end["global_entropy"]
        flown = [(d, h0 - h) for _, d, h in trace]
        distance = float(np.sum(end["distance_per_uav"]))
        uavs = len(end["distance_per_uav"])
        budget = self.distance_budget * uavs
        pct = [100.0 * (h0 - h) / h0 if h0 > 0 else math.nan for _, _, h in trace]
        true_p = [world.belief(t)[c - 1] for t, c in enumerate(world.true_classes())]
        return {
            "initial_entropy_bits": h0,
            "removed_at_distance_bits": [removed_within(flown, d * uavs) for d in CURVE_DISTANCES],
            "budget_removed_pct": 100.0 * removed_within(flown, budget) / h0 if h0 > 0 else math.nan,
            "bits_per_100m_budget": 100.0 * removed_within(flown, budget) / budget,
            "removed_by_t_pct": [p for (t, _, _), p in zip(trace, pct) if t <= self.time_budget + 1e-9][-1],
            "entropy_auc_pct": removed_area(pct, self.spec["max_steps"]),
            "time_to_half_s": first_reaching(trace, (1.0 - HALF) * h0, 0),
            "distance_to_half_m": first_reaching(trace, (1.0 - HALF) * h0, 1),
            "entropy_removed_bits": removed,
            "entropy_removed_pct": 100.0 * removed / h0 if h0 > 0 else math.nan,
            "accuracy": end["accuracy"],
            "log_loss_bits": float(np.mean([-math.log2(max(p, 1e-12)) for p in true_p])) if true_p else math.nan,
            "distance_m": distance,
            "bits_per_100m": 100.0 * removed / distance if distance > 0 else math.nan,
            "collisions": float(end["collisions"]),
            "collisions_by_kind": self.collisions,
            "local_minima_per_uav": local_minima_per_uav,
            "episode_return": self.episode_return,
            "redundant_measurements": end["redundant_measurements"],
            "repeat_readings": self.repeats,
            "disagreement_bits": end["disagreement"],
            "messages": end["communication"]["messages"],
            "records_lost": end["communication"]["records_lost"],
        }
