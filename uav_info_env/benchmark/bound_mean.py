"""A bound on the *expected* headline (the mean over episodes), beside the sure bound of
`uav_info_env.benchmark.bound` (docs/baselines.md, "The bound on the mean", gives the argument).

The engine draws each hidden class from its target's prior, independently per target (unless the
scenario fixes it), and each reading from the sensor model's row of the true class (eq. (3)); the
team's belief is the exact Bayes posterior (eq. (4)). Couple every possible reading of a pair
(UAV, target) with one draw ``Z_jt`` made in advance: without re-measurement a UAV reads a target at
most once, so the episode is a function of these draws. Target ``t``'s entropy then only ever takes
the values ``H(post_S)`` for the sets ``S`` of its readers in reach, and the headline, which takes
the best step within the budget, is at most ``Σ_t G_t`` with ``G_t = max_S (H_t − H(post_S))⁺``,
whatever the policy's order, stopping and adaptivity. ``E[G_t]`` depends on the target alone:

- one or two readers in reach: computed exactly (every reading pair);
- three or more, the class drawn from the prior: ``E[H_t − H(post_R)] = I(X; Z_R)`` (all readers)
  is bounded by proof (`information_bound`), plus the expected rise of the entropy after its lowest
  point, ``E[G_t] − I(X; Z_R)``, which is *estimated* by Monte Carlo (`rise_estimate`: mean + 4
  standard errors, seeded), not proved;
- three or more, the class fixed by the scenario: the sure bound's value for the target.

Each is capped at ``H_t``.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .bound_information import entropy_bits

__all__ = [
    "MAX_RISE_READERS",
    "RISE_MARGIN_SE",
    "expected_gain_exact",
    "gaussian_information_bound",
    "information_bound",
    "mutual_information",
    "rise_estimate",
    "target_mean_bound",
]

# Standard errors added to the Monte Carlo estimate of the rise (module doc).
RISE_MARGIN_SE = 4.0
# The rise is estimated over every subset of the readers: up to this many (2^16 subsets).
MAX_RISE_READERS = 16
# The estimator's seed (fixed: the bound is reproducible).
RISE_SEED = 20240603

_CACHE: dict[tuple, dict[str, float]] = {}


def mutual_information(prior: np.ndarray, likelihood: np.ndarray) -> float:
    """``I(X; Z)`` (bits) of one reading of a sensor with ``likelihood`` (K × R) on a class drawn
    from ``prior``."""
    marginal = prior @ likelihood
    return float(entropy_bits(marginal) - prior @ entropy_bits(likelihood, axis=1))


def gaussian_information_bound(prior: np.ndarray, likelihood: np.ndarray, sigma: float, readers: int) -> float:
    """An upper bound (bits) on ``I(X; Z_1..Z_m)`` for ``m = readers`` readings of one sensor with
    ``likelihood`` (K × R, readings indexed 0..R−1), class drawn from ``prior``. For any law ``Q`` of
    the readings, ``I(X; Z) = Σ_x p(x) D(P_{Z|x} ‖ Q) − D(P_Z ‖ Q) ≤ Σ_x p(x) D(P_{Z|x} ‖ Q)``;
    ``Q`` is the marginal of readings whose rows are sampled normal densities of std ``σ̂`` with
    ``σ̂² = σ² + 1/12`` (a unit bin's variance), under which ``log Q(z)`` depends only on ``Σ z_j``
    and ``Σ z_j²``, so the bound needs only the law of ``Σ Z_j`` given ``x`` (an m-fold convolution)."""
    num_classes, num_readings = likelihood.shape
    s2 = sigma * sigma + 1.0 / 12.0
    z = np.arange(num_readings, dtype=float)
    x = np.arange(num_classes, dtype=float)
    log_rows = -((z[None, :] - x[:, None]) ** 2) / (2.0 * s2)
    log_norm = _logsumexp(log_rows, axis=1)
    sums = np.arange(readers * (num_readings - 1) + 1, dtype=float)
    live = prior > 0
    # log g(s) = log Σ_x' p(x') N(x')^-m exp((2 x' s − m x'²) / 2σ̂²): log Q(z) = log g(Σz) − Σz²/2σ̂².
    exponent = (np.log(prior[live]) - readers * log_norm[live])[:, None] + (
        2.0 * x[live, None] * sums[None, :] - readers * x[live, None] ** 2
    ) / (2.0 * s2)
    log_g = _logsumexp(exponent, axis=0)
    row_entropy = entropy_bits(likelihood, axis=1)
    second_moment = likelihood @ (z * z)
    total = 0.0
    for c in np.flatnonzero(live):
        law = likelihood[c]
        for _ in range(readers - 1):
            law = np.convolve(law, likelihood[c])
        mass = law > 0
        cross_nats = readers * second_moment[c] / (2.0 * s2) - float(law[mass] @ log_g[mass])
        total += prior[c] * (cross_nats / math.log(2.0) - readers * row_entropy[c])
    return float(total)


def _logsumexp(a: np.ndarray, axis: int) -> np.ndarray:
    top = a.max(axis=axis, keepdims=True)
    return np.squeeze(top, axis=axis) + np.log(np.exp(a - top).sum(axis=axis))


def information_bound(prior: np.ndarray, sensors: list[tuple[dict, np.ndarray]]) -> float:
    """An upper bound (bits) on ``I(X; Z_R)`` for one reading by each of ``sensors`` ((scenario
    sensor spec, likelihood) pairs): readings of different sensors are independent given the
    class, so ``I`` is at most the sum over groups of identical sensors (chain rule, and
    conditioning does not increase entropy); a group of normal sensors is bounded by
    `gaussian_information_bound`, another group by its readers' single-reading informations."""
    groups: dict[str, list[tuple[dict, np.ndarray]]] = {}
    for spec, likelihood in sensors:
        groups.setdefault(json.dumps(spec, sort_keys=True), []).append((spec, likelihood))
    total = 0.0
    for members in groups.values():
        spec, likelihood = members[0]
        if spec["kind"] == "gaussian":
            total += gaussian_information_bound(prior, likelihood, float(spec["sigma"]), len(members))
        else:
            total += len(members) * mutual_information(prior, likelihood)
    return total


def _weights(prior: np.ndarray, fixed_class: int | None) -> np.ndarray:
    """The law of the hidden class: the prior, or all mass on the scenario's fixed class (1-based)."""
    if fixed_class is None:
        return prior
    w = np.zeros_like(prior)
    w[fixed_class - 1] = 1.0
    return w


def expected_gain_exact(prior: np.ndarray, sensors: list[np.ndarray], fixed_class: int | None = None) -> float:
    """``E[max_S (H(prior) − H(post_S))⁺]`` (bits) over the subsets ``S`` of one or two readers with
    likelihoods ``sensors``, the class drawn from ``prior`` (or fixed, 1-based), every reading
    (pair) enumerated."""
    h0 = float(entropy_bits(prior))
    w = _weights(prior, fixed_class)
    if not sensors:
        return 0.0
    if len(sensors) == 1:
        joint = prior[:, None] * sensors[0]
        mass = joint.sum(axis=0)
        keep = mass > 0
        gain = np.zeros_like(mass)
        gain[keep] = np.maximum(0.0, h0 - entropy_bits(joint[:, keep] / mass[keep], axis=0))
        return float(w @ (sensors[0] @ gain))
    first, second = sensors
    single = [np.zeros(s.shape[1]) for s in sensors]
    for k, s in enumerate(sensors):
        joint = prior[:, None] * s
        mass = joint.sum(axis=0)
        keep = mass > 0
        single[k][keep] = h0 - entropy_bits(joint[:, keep] / mass[keep], axis=0)
    total = 0.0
    for z in range(first.shape[1]):
        reach = w * first[:, z]
        if not reach.any():
            continue
        joint = (prior * first[:, z])[:, None] * second
        mass = joint.sum(axis=0)
        keep = mass > 0
        gain = np.zeros(second.shape[1])
        gain[keep] = h0 - entropy_bits(joint[:, keep] / mass[keep], axis=0)
        best = np.maximum(np.maximum(gain, single[1]), max(single[0][z], 0.0))
        total += float(reach @ (second @ best))
    return total


def rise_estimate(prior: np.ndarray, sensors: list[np.ndarray], samples: int | None = None) -> tuple[float, float]:
    """A Monte Carlo estimate (bits) of ``E[max_S (H_0 − H_S)⁺] − E[H_0 − H_R]`` for the readers
    ``R`` with likelihoods ``sensors`` (class from ``prior``, readings from the rows, every subset
    ``S`` of ``R``), with its standard error: the mean rise of the entropy above its lowest point."""
    m = len(sensors)
    if samples is None:
        samples = max(200, min(4000, (1 << 22) >> m))
    rng = np.random.default_rng(RISE_SEED)
    classes = rng.choice(len(prior), size=samples, p=prior / prior.sum())
    rows = []
    for likelihood in sensors:
        cdf = np.cumsum(likelihood, axis=1)
        u = rng.random(samples)
        z = np.minimum((cdf[classes] < u[:, None]).sum(axis=1), likelihood.shape[1] - 1)
        rows.append(likelihood[:, z].T)
    h0 = float(entropy_bits(prior))
    best = np.zeros(samples)
    final = np.zeros(samples)

    def visit(j: int, belief: np.ndarray, nonempty: bool) -> None:
        """Depth first over the subsets: reader ``j`` left out, then taken."""
        nonlocal best, final
        if j == m:
            if nonempty:
                gain = h0 - entropy_bits(belief, axis=1)
                best = np.maximum(best, gain)
                final = gain  # the last leaf visited is the full set
            return
        visit(j + 1, belief, nonempty)
        product = belief * rows[j]
        visit(j + 1, product / product.sum(axis=1, keepdims=True), True)

    visit(0, np.tile(prior, (samples, 1)), False)
    rise = best - final
    return float(rise.mean()), float(rise.std(ddof=1) / math.sqrt(samples))


def target_mean_bound(prior: np.ndarray, sensors: list[tuple[dict, np.ndarray]], fixed_class: int | None,
                      sure_value: float) -> dict[str, float]:  # fmt: skip
    """The bound (bits) on the expected ``G_t`` (module doc) of a target with ``prior``, read by
    the UAVs in reach whose (sensor spec, likelihood) pairs are ``sensors``, its class ``fixed_class``
    (1-based) or drawn from the prior (None); ``sure_value`` is the sure bound's value for it.
    Returns ``bits`` (the bound, at most the prior's entropy) and ``estimated_bits`` (the part of
    it that is a Monte Carlo estimate, not proved)."""
    keys = sorted(json.dumps(spec, sort_keys=True) for spec, _ in sensors)
    # The sure value is used only for a fixed class read by three or more: only then part of the key.
    used = fixed_class is not None and len(sensors) > 2 or len(sensors) > MAX_RISE_READERS
    key = (prior.tobytes(), fixed_class, tuple(keys), sure_value if used else None)
    if key not in _CACHE:
        _CACHE[key] = _target_mean_bound(prior, sensors, fixed_class, sure_value)
    return _CACHE[key]


def _target_mean_bound(prior, sensors, fixed_class, sure_value) -> dict[str, float]:
    h0 = float(entropy_bits(prior))
    likelihoods = [likelihood for _, likelihood in sorted(sensors, key=lambda s: json.dumps(s[0], sort_keys=True))]
    if len(sensors) <= 2:
        return {"bits": min(h0, expected_gain_exact(prior, likelihoods, fixed_class)), "estimated_bits": 0.0}
    if fixed_class is not None or len(sensors) > MAX_RISE_READERS:
        return {"bits": min(h0, sure_value), "estimated_bits": 0.0}
    proved = information_bound(prior, sensors)
    if proved >= h0:
        return {"bits": h0, "estimated_bits": 0.0}
    mean, se = rise_estimate(prior, likelihoods)
    rise = max(0.0, mean + RISE_MARGIN_SE * se)
    return {"bits": min(h0, proved + rise), "estimated_bits": min(h0, proved + rise) - proved}
