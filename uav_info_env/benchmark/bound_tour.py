"""The travel side of the upper bound (`uav_info_env.benchmark.bound`; docs/baselines.md, "The
upper bound", steps 4-6): what the team can read within its distance budget.

Every UAV's path visits, in order, points of the reading regions of the targets it reads
(`bound_geometry`), so its length is at least the sum of the lower-bound distances between
consecutive regions (its start first). Two bounds on the most the team can remove:

- `exact_team_bound`, for teams of one or two UAVs and few targets: each UAV's shortest such tour
  of every subset of targets (Held-Karp over subsets), then every pair of subsets whose tours fit
  in the budget together.
- `knapsack_bound`, for any team: each reading is charged its incoming leg, at least the distance
  to the target's region from the UAV's start or from the nearest other region; per target, the
  readers (a choice among options of cost and value) form a multiple-choice knapsack under the team
  budget, whose linear relaxation (greedy over each target's concave envelope) bounds it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np

# Held-Karp costs 2^T·T² per UAV and the two-UAV search 4^T·T: the exact bound is used up to this
# many targets (4^10 ≈ 10^6 subset pairs).
MAX_EXACT_TARGETS = 10
# The exact bound enumerates every UAV's subsets jointly: up to this many UAVs.
MAX_EXACT_UAVS = 2


def shortest_tours(start_leg: Sequence[float], leg: np.ndarray) -> np.ndarray:
    """Per subset of the targets (bit ``t`` of the index set when target ``t`` is in it), the least
    length of a path from the start through every target's region, when ``start_leg[t]`` bounds
    the way from the start to target ``t`` and ``leg[a, b]`` the way from ``a`` to ``b``
    (Held-Karp). ``inf`` where a target cannot be reached."""
    n = len(start_leg)
    size = 1 << n
    # best[mask, last]: the shortest path through ``mask`` that ends at ``last``.
    best = np.full((size, max(n, 1)), math.inf)
    for t in range(n):
        best[1 << t, t] = start_leg[t]
    leg = np.asarray(leg, dtype=float)
    for mask in range(1, size):
        row = best[mask]
        if not np.isfinite(row).any():
            continue
        # Extend to every target outside the mask: min over the last one.
        through = (row[:, None] + leg).min(axis=0)
        for u in range(n):
            if not mask >> u & 1 and through[u] < best[mask | 1 << u, u]:
                best[mask | 1 << u, u] = through[u]
    tours = best.min(axis=1)
    tours[0] = 0.0
    return tours


def exact_team_bound(tours: Sequence[np.ndarray], value: Callable[[tuple[int, ...]], np.ndarray],
                     budget: float, num_targets: int) -> float:  # fmt: skip
    """The most entropy (bits) a team of one or two UAVs can remove within ``budget`` (m, the
    team's): ``tours[j]`` is UAV ``j``'s `shortest_tours`, ``value(readers)`` the per-target array of
    the bits a target read by exactly the UAVs ``readers`` can lose. The maximum over every
    assignment of subsets whose tours fit in the budget together."""
    size = 1 << num_targets
    bits = (np.arange(size)[:, None] >> np.arange(num_targets)[None, :]) & 1
    if len(tours) == 1:
        gains = value((0,))
        total = bits @ gains
        return float(total[tours[0] <= budget].max())
    first, second = tours
    alone = [value(()), value((0,)), value((1,)), value((0, 1))]
    total = np.zeros((size, size))
    for t in range(num_targets):
        table = np.array([[alone[0][t], alone[2][t]], [alone[1][t], alone[3][t]]])
        total += table[bits[:, t][:, None], bits[:, t][None, :]]
    fits = first[:, None] + second[None, :] <= budget
    return float(total[fits].max())


def concave_steps(options: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """The (cost, gain) steps of the upper concave envelope of ``options`` (cost ≥ 0, value) with
    (0, 0), from the origin, steepest first: a target's part of the knapsack's linear relaxation."""
    finite = [(float(c), float(v)) for c, v in options if math.isfinite(c)]
    # What the target is worth at no cost starts the envelope (a free option is always taken).
    free = max([0.0] + [v for c, v in finite if c <= 0.0])
    points = sorted({(0.0, free), *((c, v) for c, v in finite if c > 0.0 and v > free)})
    hull: list[tuple[float, float]] = []
    for c, v in points:
        if hull and c == hull[-1][0]:
            hull.pop()  # the same cost, sorted by value: keep the larger
        while len(hull) >= 2:
            (c1, v1), (c2, v2) = hull[-2], hull[-1]
            # Drop the middle point when it lies on or below the chord from hull[-2] to (c, v).
            if (v2 - v1) * (c - c1) <= (v - v1) * (c2 - c1):
                hull.pop()
            else:
                break
        hull.append((c, v))
    steps = [(0.0, free)] if free > 0.0 else []
    for (c1, v1), (c2, v2) in itertools.pairwise(hull):
        if v2 <= v1:
            break  # a costlier option worth no more is never chosen
        steps.append((c2 - c1, v2 - v1))
    return steps


def knapsack_bound(options: Sequence[Sequence[tuple[float, float]]], budget: float) -> float:
    """The linear relaxation of the multiple-choice knapsack: per target, one of its ``options``
    (cost m, value bits) or nothing, total cost within ``budget`` (m); the most value, taking the
    steps of every target's concave envelope steepest first (the last one in part)."""
    steps = [s for target in options for s in concave_steps(target)]
    steps.sort(key=lambda s: -math.inf if s[0] == 0.0 else -s[1] / s[0])
    left, total = budget, 0.0
    for cost, gain in steps:
        if cost <= left:
            left -= cost
            total += gain
        else:
            total += gain * left / cost
            break
    return total
