"""An upper bound, by proof, on the benchmark's headline: the entropy removed within an entry's
distance budget as % of the episode's initial entropy (docs/baselines.md gives the argument).

Given full knowledge of an episode (the UAVs' start positions, every target's position, shape,
prior and true class, the sensors and their fields of view), for each target ``t``:

1. **Reach.** A reading counts toward the headline only if it is taken at a step at which the team
   has flown at most ``B = distance_budget × N`` metres in total. A UAV's displacement from its start
   is at most its own path length, which is at most the team's. A UAV can read ``t`` only when its
   field of view, placed at its (gimbal-stabilised: level, turned by yaw) body, intersects ``t``'s
   shape, which lies within ``ρ_t`` of ``t``'s centre (`shape_radius`). The sensor origin is then in
   a region around the centre (`reading_region`): for a downward cone of half-angle α and depth L
   (a frustum: its far corners), every FOV point lies at most L below the origin, not above it,
   and within ``L·tan α`` of it horizontally, so the origin lies in the vertical cylinder of radius
   ``L·tan α + ρ_t`` from ``ρ_t`` below to ``L + ρ_t`` above the centre; for a ball or box FOV, in the
   ball of radius (farthest FOV point from the origin) + ``ρ_t``. UAV ``j`` can therefore read ``t``
   within the budget only if its start is within ``B`` of that region: ``U_t`` is the set of such
   UAVs.
2. **One reading per UAV.** Without ``allow_remeasurement`` a UAV reads a target at most once, so
   ``t``'s belief at the end is ``prior_t × Π_{j ∈ S} L_j(z_j | ·)`` normalised, for some subset
   ``S ⊆ U_t`` and readings ``z_j`` each possible under ``t``'s true class (``L_j(z_j | x_true) > 0``).
3. **Per target.** ``t`` then loses at most ``H(prior_t) − min_{S, z} H(posterior)``. This is
   computed exactly when ``|U_t| ≤ 2`` (every subset and every reading combination, eq. (4)'s
   update); with three or more UAVs in reach (or re-measurement allowed) it is bounded by
   ``H(prior_t)`` (entropy is never negative).
4. **Sum.** Global entropy is the sum of the targets' entropies, and each target's bound holds
   whatever the others' readings are, so the sum of the per-target bounds bounds the removal.

The bound ignores obstacles, occlusion, dwell time, the step limit and the dynamics, so it is
loose where many UAVs reach every target (then it is the initial entropy: 100 %).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core as uie
from ..envs.parallel import parallel_env
from ..errors import ParameterError

# Above this many readings per sensor pair the exact two-UAV enumeration is skipped (bounded
# by the prior's entropy instead): 4096 x 4096 combinations is the largest K the engine allows.
MAX_PAIR_READINGS = 4096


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


def distance_to_reading_region(start: np.ndarray, centre: np.ndarray, fov: dict, radius: float) -> float:
    """A lower bound (m) on how far a UAV starting at ``start`` must move before its field of view
    ``fov`` (a scenario's FOV spec) can intersect a shape within ``radius`` of ``centre``: the
    distance from ``start`` to the region its sensor origin must be in (see the module's step 1)."""
    offset = np.asarray(start, dtype=float) - np.asarray(centre, dtype=float)
    shape = fov["shape"]
    if shape in ("cone", "frustum"):
        depth = float(fov["range"])
        if shape == "cone":
            across = depth * math.tan(fov["half_angle"])
        else:
            across = depth * math.hypot(math.tan(fov["half_angle_x"]), math.tan(fov["half_angle_y"]))
        horizontal = max(0.0, math.hypot(offset[0], offset[1]) - (across + radius))
        vertical = max(0.0, -radius - offset[2], offset[2] - (depth + radius))
        return math.hypot(horizontal, vertical)
    if shape == "ball":
        reach = float(np.linalg.norm(fov.get("center", [0.0, 0.0, 0.0])) + fov["radius"])
    elif shape == "box":
        reach = float(np.linalg.norm(fov.get("center", [0.0, 0.0, 0.0])) + np.linalg.norm(fov["half_extents"]))
    else:
        raise ParameterError(f"fov.shape: unknown shape {shape!r}")
    return max(0.0, float(np.linalg.norm(offset)) - reach - radius)


def sensor_likelihood(spec: dict, num_classes: int) -> np.ndarray:
    """The ``num_classes × readings`` likelihood matrix ``p(z | x)`` of a scenario's sensor spec,
    as the engine builds it (eq. (3))."""
    kind = spec["kind"]
    if kind == "gaussian":
        model = uie.SensorModel.gaussian(spec["sigma"], num_classes)
    elif kind == "range_limited":
        model = uie.SensorModel.range_limited(
            spec["lo"], spec["hi"], spec["sigma"], num_classes, spec.get("outside", "confined")
        )
    elif kind == "table":
        model = uie.SensorModel.table(np.asarray(spec["matrix"], dtype=float))
    else:
        raise ParameterError(f"sensor.kind: unknown kind {kind!r}")
    return np.asarray(model.likelihood())


def entropy_bits(p: np.ndarray, axis: int = -1) -> np.ndarray:
    """Shannon entropy (bits) of PMFs along ``axis`` (``p`` normalised along it)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(p > 0, -p * np.log2(np.where(p > 0, p, 1.0)), 0.0)
    return terms.sum(axis=axis)


def min_entropy_one(prior: np.ndarray, likelihood: np.ndarray, true_class: int) -> float:
    """The smallest posterior entropy (bits) after one reading of a sensor with ``likelihood``
    (K × R) on a target with ``prior``: over the readings possible under ``true_class`` (1-based)."""
    possible = likelihood[true_class - 1] > 0
    joint = prior[:, None] * likelihood[:, possible]
    return float(entropy_bits(joint / joint.sum(axis=0), axis=0).min())


def min_entropy_two(prior: np.ndarray, first: np.ndarray, second: np.ndarray, true_class: int) -> float:
    """The smallest posterior entropy (bits) after one reading of each of two sensors, over
    every pair of readings possible under ``true_class``."""
    a = first[:, first[true_class - 1] > 0]
    b = second[:, second[true_class - 1] > 0]
    best = math.inf
    for z in range(a.shape[1]):
        joint = (prior * a[:, z])[:, None] * b
        mass = joint.sum(axis=0)
        keep = mass > 0
        if keep.any():
            best = min(best, float(entropy_bits(joint[:, keep] / mass[keep], axis=0).min()))
    return best


def target_bound(prior: np.ndarray, true_class: int, sensors: list[np.ndarray], remeasure: bool) -> float:
    """The most entropy (bits) a target can lose to readings by the UAVs whose likelihoods are
    ``sensors`` (those in reach, at most one reading each unless ``remeasure``)."""
    h0 = float(entropy_bits(prior))
    if not sensors:
        return 0.0
    if remeasure or len(sensors) > 2:
        return h0
    lowest = min(min_entropy_one(prior, s, true_class) for s in sensors)
    if len(sensors) == 2 and max(s.shape[1] for s in sensors) <= MAX_PAIR_READINGS:
        lowest = min(lowest, min_entropy_two(prior, sensors[0], sensors[1], true_class))
    elif len(sensors) == 2:
        return h0
    return max(0.0, h0 - lowest)


def episode_bound(env, seed: int, distance_budget: float) -> dict:
    """The upper bound on the headline of the episode ``env.reset(seed=seed)`` starts, with
    ``distance_budget`` m per UAV: ``budget_removed_pct`` (% of the initial entropy), the bound in
    bits, the initial entropy and per target the UAVs in reach. Resets ``env``."""
    env.reset(seed=seed)
    world = env.world
    spec = world.scenario.to_dict()
    uavs = spec["uavs"]
    team_budget = distance_budget * len(uavs)
    starts = np.asarray(world.configurations())[:, :3]
    centres = np.asarray(world.target_positions())[:, :3]
    classes = np.asarray(world.true_classes())
    k = spec["num_classes"]
    cache: dict[str, np.ndarray] = {}

    def likelihood(j: int) -> np.ndarray:
        key = repr(sorted(uavs[j]["sensor"].items()))
        if key not in cache:
            cache[key] = sensor_likelihood(uavs[j]["sensor"], k)
        return cache[key]

    h0 = float(world.total_entropy)
    bits, reach = 0.0, []
    for t, target in enumerate(spec["targets"]):
        radius = shape_radius(target["shape"])
        near = [
            j for j in range(len(uavs))
            if distance_to_reading_region(starts[j], centres[t], uavs[j]["fov"], radius) <= team_budget
        ]  # fmt: skip
        reach.append(near)
        prior = np.asarray(world.belief(t), dtype=float)
        bits += target_bound(prior, int(classes[t]), [likelihood(j) for j in near], spec["allow_remeasurement"])
    return {
        "budget_removed_pct": 100.0 * bits / h0 if h0 > 0 else math.nan,
        "bound_bits": bits,
        "initial_entropy_bits": h0,
        "uavs_in_reach": reach,
    }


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
    for t, near in enumerate(bound["uavs_in_reach"]):
        print(f"  target {t}: UAVs in reach {near}")


if __name__ == "__main__":
    main()
