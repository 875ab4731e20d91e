"""An upper bound, by proof, on the benchmark's headline: the entropy removed within an entry's
distance budget as % of the episode's initial entropy (docs/baselines.md, "The upper bound", gives
the argument step by step).

Given full knowledge of an episode (the UAVs' start positions, every target's position, shape,
prior and true class, the sensors, their fields of view and the flight ceiling):

1. **Regions** (`bound_geometry`). A UAV reads a target only from its reading region, and only
   readings taken by the step at which the team has flown ``B = distance_budget × N`` metres count.
2. **Information** (`bound_information`). Without ``allow_remeasurement`` a UAV reads a target at
   most once, and a target read by a set of UAVs loses at most ``H(prior) − min H(posterior)`` over
   the readings possible under its true class: exact for one or two readers, the prior's entropy
   for three or more.
3. **Travel** (`bound_tour`). Each UAV's path passes through the regions of the targets it reads,
   in some order: for one or two UAVs and at most ten targets, every pair of subsets whose shortest
   tours fit in ``B`` together is tried (exact); otherwise each reading is charged the least leg
   that can lead into its region and a knapsack's linear relaxation bounds what fits in ``B``.

The bound ignores obstacles, occlusion, dwell time, the step limit and the dynamics, and takes the
most favourable reading that has any probability, so that it holds on every episode.

Beside it, `episode_bound` gives a bound on the *expected* headline over the hidden classes and the
readings (`bound_mean`; ``mean_bound_pct``), which a single episode can exceed.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict

import numpy as np

from .. import _core as uie
from ..envs.parallel import parallel_env
from .bound_geometry import ReadingRegion, distance_to_reading_region, reading_region, shape_radius
from .bound_information import (
    MAX_PAIR_READINGS,
    entropy_bits,
    min_entropy_one,
    min_entropy_two,
    sensor_likelihood,
    target_bound,
)
from .bound_mean import target_mean_bound
from .bound_tour import MAX_EXACT_TARGETS, MAX_EXACT_UAVS, exact_team_bound, knapsack_bound, shortest_tours

__all__ = [
    "BOUND_VERSION",
    "MAX_PAIR_READINGS",
    "distance_to_reading_region",
    "entropy_bits",
    "episode_bound",
    "min_entropy_one",
    "min_entropy_two",
    "sensor_likelihood",
    "shape_radius",
    "target_bound",
    "target_mean_bound",
]

# Stored with the board's bounds: a board whose bounds were computed by another version of this
# argument has them recomputed when it is loaded.
BOUND_VERSION = 3
# The most readers of one target whose entropy bound is computed (three or more: the prior's).
MAX_COUNTED_READERS = 3

_TARGET_VALUES: dict[tuple, float] = {}


def _cached_target_bound(prior: np.ndarray, true_class: int, keys: tuple[str, ...],
                         sensors: list[np.ndarray], remeasure: bool) -> float:  # fmt: skip
    """`target_bound`, remembered per (prior, true class, sensor kinds): the suites reuse them."""
    key = (prior.tobytes(), true_class, tuple(sorted(keys)), remeasure)
    if key not in _TARGET_VALUES:
        order = sorted(range(len(keys)), key=lambda i: keys[i])
        _TARGET_VALUES[key] = target_bound(prior, true_class, [sensors[i] for i in order], remeasure)
    return _TARGET_VALUES[key]


def episode_bound(env, seed: int, distance_budget: float) -> dict:
    """The upper bound on the headline of the episode ``env.reset(seed=seed)`` starts, with
    ``distance_budget`` m per UAV: ``budget_removed_pct`` (% of the initial entropy), the bound in
    bits, the initial entropy, ``method`` (``"exact tours"`` or ``"knapsack"``: module doc, step 3)
    and per target the UAVs whose start is within the team budget of its region. Resets ``env``."""
    env.reset(seed=seed)
    world = env.world
    spec = world.scenario.to_dict()
    uavs = spec["uavs"]
    n = len(uavs)
    team_budget = distance_budget * n
    starts = np.asarray(world.configurations())[:, :3]
    centres = np.asarray(world.target_positions())[:, :3]
    classes = np.asarray(world.true_classes())
    remeasure = bool(spec["allow_remeasurement"])
    ceiling = float(spec["workspace"]["max"][2]) if "workspace" in spec else math.inf
    keys = [json.dumps(u["sensor"], sort_keys=True) for u in uavs]
    likelihoods: dict[str, np.ndarray] = {}
    for j, key in enumerate(keys):
        if key not in likelihoods:
            likelihoods[key] = sensor_likelihood(uavs[j]["sensor"], spec["num_classes"])
    priors = [np.asarray(world.belief(t), dtype=float) for t in range(len(centres))]
    num_targets = len(priors)
    radii = [shape_radius(t["shape"]) for t in spec["targets"]]
    regions: list[list[ReadingRegion]] = [
        [reading_region(u["fov"], centres[t], radii[t], ceiling) for t in range(num_targets)] for u in uavs
    ]
    start_leg = np.array([[regions[j][t].distance_from(starts[j]) for t in range(num_targets)] for j in range(n)])
    legs = np.array(
        [[[regions[j][a].distance_to(regions[j][b]) if a != b else math.inf for b in range(num_targets)]
          for a in range(num_targets)] for j in range(n)]
    ).reshape(n, num_targets, num_targets)  # fmt: skip

    def value(t: int, readers: tuple[int, ...]) -> float:
        """The most bits target ``t`` can lose when read by the UAVs ``readers`` (at most three counted)."""
        if not readers:
            return 0.0
        if len(readers) >= MAX_COUNTED_READERS:
            return float(entropy_bits(priors[t]))
        chosen = [keys[j] for j in readers]
        return _cached_target_bound(priors[t], int(classes[t]), tuple(chosen),
                                    [likelihoods[k] for k in chosen], remeasure)  # fmt: skip

    if n <= MAX_EXACT_UAVS and num_targets <= MAX_EXACT_TARGETS:
        tours = [shortest_tours(start_leg[j], legs[j]) for j in range(n)]
        bits = exact_team_bound(
            tours, lambda readers: np.array([value(t, readers) for t in range(num_targets)]), team_budget, num_targets
        )
        method = "exact tours"
    else:
        # Each reading's incoming leg: from the UAV's start or from another target's region.
        charge = np.minimum(start_leg, legs.min(axis=1)) if num_targets > 1 else start_leg
        bits = knapsack_bound([_reader_options(t, charge[:, t], keys, team_budget, value) for t in range(num_targets)],
                              team_budget)  # fmt: skip
        method = "knapsack"
    h0 = float(world.total_entropy)
    reach = [[j for j in range(n) if start_leg[j, t] <= team_budget] for t in range(num_targets)]
    if remeasure:  # the coupling of bound_mean needs one reading per (UAV, target): the sure values
        mean_parts = [{"bits": value(t, tuple(reach[t])), "estimated_bits": 0.0} for t in range(num_targets)]
    else:
        mean_parts = [
            target_mean_bound(
                priors[t],
                [(uavs[j]["sensor"], likelihoods[keys[j]]) for j in reach[t]],
                spec["targets"][t].get("true_class"),
                value(t, tuple(reach[t])),
            )
            for t in range(num_targets)
        ]
    # Whether a target is read at all is decided before anything about its class is known, so
    # E[G_t] times the chance it is read bounds its share: the travel constrains those chances
    # as it constrains the readings (the same tours or knapsack, one value per target read). A
    # policy told the hidden classes is bounded by the plain sum of the values instead.
    worth = np.array([p["bits"] for p in mean_parts])
    if method == "exact tours":
        mean_bits = exact_team_bound(tours, lambda readers: worth if readers else np.zeros(num_targets),
                                     team_budget, num_targets)  # fmt: skip
    else:
        cheapest = charge.min(axis=0)
        mean_bits = knapsack_bound([[(float(cheapest[t]), float(worth[t]))] if cheapest[t] <= team_budget else []
                                    for t in range(num_targets)], team_budget)  # fmt: skip
    mean_bits = min(mean_bits, float(worth.sum()))
    # Entropy is never negative; a sum within rounding of the whole is the whole (a larger number,
    # so still a bound).
    bits = h0 if bits >= h0 - 1e-9 else bits
    return {
        "budget_removed_pct": 100.0 * bits / h0 if h0 > 0 else math.nan,
        "bound_bits": bits,
        "initial_entropy_bits": h0,
        "method": method,
        "mean_bound_pct": 100.0 * mean_bits / h0 if h0 > 0 else math.nan,
        "mean_bound_bits": mean_bits,
        "mean_bound_estimated_bits": sum(p["estimated_bits"] for p in mean_parts),
        "uavs_in_reach": reach,
    }


def _reader_options(t: int, charge: np.ndarray, keys: list[str], budget: float, value) -> list[tuple[float, float]]:
    """Target ``t``'s options for the knapsack: for each kind of reader set (its sensors, one or
    two readers; or any three or more), the least sum of its readers' charges and the most bits it
    can remove. Readers charged more than ``budget`` are left out."""
    by_sensor: dict[str, list[tuple[float, int]]] = defaultdict(list)
    for j, c in enumerate(charge):
        if c <= budget:
            by_sensor[keys[j]].append((float(c), j))
    for cheapest in by_sensor.values():
        cheapest.sort()
    kinds = sorted(by_sensor)
    options = []
    for i, a in enumerate(kinds):
        first = by_sensor[a][0]
        options.append((first[0], value(t, (first[1],))))
        for b in kinds[i:]:
            pool = by_sensor[a][1:] if b == a else by_sensor[b]
            if pool:
                options.append((first[0] + pool[0][0], value(t, (first[1], pool[0][1]))))
    everyone = sorted(reader for group in by_sensor.values() for reader in group)[:MAX_COUNTED_READERS]
    if len(everyone) == MAX_COUNTED_READERS:
        options.append((sum(c for c, _ in everyone), value(t, tuple(j for _, j in everyone))))
    return options


def main(argv: list[str] | None = None) -> None:
    """Prints the bound of one (entry, seed) of a suite, with the UAVs in reach of each target."""
    import argparse

    from ..cli import HelpFormatter
    from ..suite import DEFAULT_SUITE, entry_budgets, layout_seed, load_suite, scenario_of

    parser = argparse.ArgumentParser(
        prog="python -m uav_info_env.benchmark.bound", description=__doc__, formatter_class=HelpFormatter
    )
    parser.add_argument("--suite", default=DEFAULT_SUITE, help="a shipped suite's name or a suite TOML file")
    parser.add_argument("--entry", default="paper_single", help="the suite entry")
    parser.add_argument("--seed", type=int, default=0, help="the episode seed")
    args = parser.parse_args(argv)
    try:
        entries = {e["name"]: e for e in load_suite(args.suite)["entries"]}
    except uie.UavInfoError as exc:
        parser.error(str(exc))
    if args.entry not in entries:
        parser.error(f"--entry: {args.entry!r} is not in {args.suite} ({', '.join(entries)})")
    entry = entries[args.entry]
    env = parallel_env(scenario=scenario_of(entry, layout_seed(entry, args.seed)), max_steps=entry["max_steps"])
    bound = episode_bound(env, args.seed, entry_budgets(entry)[0])
    env.close()
    print(
        f"{args.entry} seed {args.seed}: at most {bound['budget_removed_pct']:.2f} % of the initial entropy "
        f"({bound['bound_bits']:.3f} of {bound['initial_entropy_bits']:.3f} bits) within the budget"
    )
    print(
        f"  expected over the hidden classes and readings: at most {bound['mean_bound_pct']:.2f} % "
        f"({bound['mean_bound_bits']:.3f} bits, of which {bound['mean_bound_estimated_bits']:.3f} estimated)"
    )
    for t, near in enumerate(bound["uavs_in_reach"]):
        print(f"  target {t}: UAVs in reach {near}")


if __name__ == "__main__":
    main()
