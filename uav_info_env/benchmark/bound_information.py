"""How much one target's entropy readings can remove, for the upper bound
(`uav_info_env.benchmark.bound`; docs/baselines.md, "The upper bound", step 3): the smallest
posterior entropy any possible readings of a set of sensors leave (eq. (4)'s update), over the
readings that have a probability under the target's true class.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core as uie
from ..errors import ParameterError

# Above this many readings per sensor pair the exact two-UAV enumeration is skipped (bounded
# by the prior's entropy instead): 4096 x 4096 combinations is the largest K the engine allows.
MAX_PAIR_READINGS = 4096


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
