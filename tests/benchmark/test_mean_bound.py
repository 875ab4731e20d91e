"""The bound on the expected headline (uav_info_env/benchmark/bound_mean.py): hand-computed cases,
the information bound against exhaustive sums, a Monte Carlo check of adaptive reading policies
simulated in numpy (independent of the engine), and the committed board's row means below it."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from uav_info_env.benchmark import bound_mean
from uav_info_env.benchmark.bound_information import entropy_bits, sensor_likelihood

BSC = np.array([[0.8, 0.2], [0.2, 0.8]])  # a binary symmetric sensor
UNIFORM2 = np.array([0.5, 0.5])


def h2(p: float) -> float:
    return -(p * math.log2(p) + (1 - p) * math.log2(1 - p))


def test_one_and_two_binary_readings_by_hand() -> None:
    # One reading leaves [0.8, 0.2] whatever it reads: 1 - H(0.8) bits, drawn class or fixed.
    one = 1.0 - h2(0.8)
    assert bound_mean.expected_gain_exact(UNIFORM2, [BSC]) == pytest.approx(one, abs=1e-14)
    assert bound_mean.expected_gain_exact(UNIFORM2, [BSC], fixed_class=2) == pytest.approx(one, abs=1e-14)
    # Two readings agree with probability 0.8² + 0.2² = 0.68 and leave [16/17, 1/17]; when they
    # disagree (0.32) the posterior is back at [0.5, 0.5], but the best step came after the first
    # reading: the headline keeps 1 - H(0.8). I(X; Z1, Z2) counts 0 there: the rise is 0.32·one.
    agree = 1.0 - h2(1.0 / 17.0)
    both = 0.68 * agree + 0.32 * one
    assert bound_mean.expected_gain_exact(UNIFORM2, [BSC, BSC]) == pytest.approx(both, abs=1e-14)
    information = 0.68 * agree
    assert information == pytest.approx(
        float(entropy_bits(np.array([0.34, 0.16, 0.16, 0.34])) - 2 * h2(0.8)), abs=1e-14
    )


def exact_information(prior: np.ndarray, likelihood: np.ndarray, readers: int) -> float:
    """I(X; Z_1..Z_m) by summing over every reading tuple."""
    marginal = np.zeros((likelihood.shape[1],) * readers)
    for c, p in enumerate(prior):
        term = p
        for _ in range(readers):
            term = np.multiply.outer(term, likelihood[c])
        marginal += term
    return float(entropy_bits(marginal.ravel()) - readers * prior @ entropy_bits(likelihood, axis=1))


@pytest.mark.parametrize("readers", [1, 2, 3])
def test_the_gaussian_information_bound_is_above_the_exhaustive_sum_and_close(readers: int) -> None:
    likelihood = sensor_likelihood({"kind": "gaussian", "sigma": 2.0}, 24)
    rng = np.random.default_rng(3)
    for prior in (np.full(24, 1 / 24), rng.dirichlet(np.ones(24))):
        exact = exact_information(prior, likelihood, readers)
        bound = bound_mean.gaussian_information_bound(prior, likelihood, 2.0, readers)
        assert exact <= bound + 1e-12
        assert bound - exact < 1e-7  # the surrogate law is that close to the readings' law (6e-9)
    # Breaking the bound's law (another sigma for the surrogate) still bounds: it is any Q.
    uniform = np.full(24, 1 / 24)
    assert exact_information(uniform, likelihood, readers) <= bound_mean.gaussian_information_bound(
        uniform, likelihood, 2.6, readers
    )


def test_subadditivity_over_groups_of_sensors() -> None:
    # Two different table sensors: I(X; Z1, Z2) <= I(X; Z1) + I(X; Z2), summed by information_bound.
    a = np.array([[0.7, 0.2, 0.1], [0.1, 0.8, 0.1], [0.3, 0.3, 0.4]])
    b = np.array([[0.5, 0.5], [0.9, 0.1], [0.2, 0.8]])
    prior = np.array([0.5, 0.3, 0.2])
    spec_a = {"kind": "table", "matrix": a.tolist()}
    spec_b = {"kind": "table", "matrix": b.tolist()}
    joint = (prior[:, None, None] * a[:, :, None] * b[:, None, :]).sum(axis=0)
    exact = float(entropy_bits(joint.ravel()) - prior @ (entropy_bits(a, axis=1) + entropy_bits(b, axis=1)))
    total = bound_mean.information_bound(prior, [(spec_a, a), (spec_b, b)])
    assert total == pytest.approx(
        bound_mean.mutual_information(prior, a) + bound_mean.mutual_information(prior, b), abs=1e-14
    )
    assert exact <= total


def simulate(prior, sensors, policy, episodes: int, rng) -> np.ndarray:
    """Per episode, the best entropy removed (bits) along the readings an adaptive ``policy``
    takes: the class drawn from ``prior``, each sensor read at most once, in the order and up to
    the point the policy chooses from the beliefs so far (numpy only)."""
    h0 = float(entropy_bits(prior))
    out = np.empty(episodes)
    cdfs = [np.cumsum(s, axis=1) for s in sensors]
    for i in range(episodes):
        x = rng.choice(len(prior), p=prior)
        belief, left, best = prior.copy(), list(range(len(sensors))), 0.0
        while left:
            j = policy(belief, left)
            if j is None:
                break
            left.remove(j)
            z = min(int(np.searchsorted(cdfs[j][x], rng.random(), side="right")), sensors[j].shape[1] - 1)
            belief = belief * sensors[j][:, z]
            belief /= belief.sum()
            best = max(best, h0 - float(entropy_bits(belief)))
        out[i] = best
    return out


@pytest.mark.slow
def test_adaptive_policies_stay_below_the_exact_two_reader_bound() -> None:
    # A three-class target and two different sensors; policies that read in a fixed order, stop
    # when the belief is confident, or read the second sensor only after an ambiguous reading.
    # Their mean best removal (50 000 episodes, simulated in numpy) stays below the bound, up to
    # 4 standard errors; hindsight (the best subset of both readings) meets it.
    a = np.array([[0.6, 0.3, 0.1], [0.2, 0.6, 0.2], [0.1, 0.3, 0.6]])
    b = np.array([[0.9, 0.1], [0.5, 0.5], [0.1, 0.9]])
    prior = np.array([0.2, 0.5, 0.3])
    bound = bound_mean.expected_gain_exact(prior, [a, b])
    rng = np.random.default_rng(11)
    policies = {
        "both": lambda belief, left: left[0],
        "second first": lambda belief, left: left[-1],
        "stop when sure": lambda belief, left: None if belief.max() > 0.7 else left[0],
        "second if unsure": lambda belief, left: left[0] if len(left) == 2 or belief.max() < 0.6 else None,
    }
    for name, policy in policies.items():
        gains = simulate(prior, [a, b], policy, 50_000, rng)
        se = gains.std(ddof=1) / math.sqrt(len(gains))
        assert gains.mean() <= bound + 4 * se, name
    # The bound is what hindsight gets: the best of every subset of the two readings.
    h0 = float(entropy_bits(prior))
    x = rng.choice(3, size=50_000, p=prior)
    za = (np.cumsum(a, axis=1)[x] < rng.random(len(x))[:, None]).sum(axis=1)
    zb = (np.cumsum(b, axis=1)[x] < rng.random(len(x))[:, None]).sum(axis=1)
    best = np.zeros(len(x))
    for rows in ([a[:, za]], [b[:, zb]], [a[:, za], b[:, zb]]):
        post = prior[:, None] * np.prod(rows, axis=0)
        best = np.maximum(best, h0 - entropy_bits(post / post.sum(axis=0), axis=0))
    se = best.std(ddof=1) / math.sqrt(len(best))
    assert best.mean() == pytest.approx(bound, abs=4 * se)


@pytest.mark.slow
def test_three_readers_monte_carlo_against_the_bound_with_its_rise() -> None:
    # Three gaussian readers on 24 classes: the policy reads all three (best step kept); its mean
    # stays below the bound (the proved information bound plus the estimated rise), which is
    # itself at most the exhaustive E[max over subsets] + 4 of its standard errors.
    spec = {"kind": "gaussian", "sigma": 2.0}
    likelihood = sensor_likelihood(spec, 24)
    prior = np.full(24, 1 / 24)
    parts = bound_mean.target_mean_bound(prior, [(spec, likelihood)] * 3, None, 10.0)
    gains = simulate(prior, [likelihood] * 3, lambda belief, left: left[0], 100_000, np.random.default_rng(5))
    se = gains.std(ddof=1) / math.sqrt(len(gains))
    assert gains.mean() <= parts["bits"] + 4 * se
    # The exhaustive expectation of the best subset.
    h0 = math.log2(24)
    exact = 0.0
    for zs in itertools.product(range(24), repeat=3):
        weight = prior * likelihood[:, zs[0]] * likelihood[:, zs[1]] * likelihood[:, zs[2]]
        if weight.sum() == 0:
            continue
        best = 0.0
        for size in (1, 2, 3):
            for subset in itertools.combinations(range(3), size):
                post = prior * np.prod([likelihood[:, zs[k]] for k in subset], axis=0)
                best = max(best, h0 - float(entropy_bits(post / post.sum())))
        exact += weight.sum() * best
    assert exact <= parts["bits"] + 1e-9
    assert parts["bits"] - exact < 0.05
    assert 0.0 < parts["estimated_bits"] < 0.05


BOARD = Path(__file__).resolve().parents[2] / "results" / "leaderboard" / "leaderboard.json"
# One-sided z for "the row's mean lies above the bound on its mean" (module doc of the test below).
Z_TOLERANCE = 4.0


def means_above(report: dict) -> list[tuple[str, str, float]]:
    """Every (row, entry) whose mean headline exceeds the mean of its pairs' bounds on the mean by
    more than Z_TOLERANCE standard errors of the paired difference, with its z."""
    bound = {(b["entry"], b["seed"]): b["mean_bound_pct"] for b in report["upper_bound"]["episodes"]}
    out = []
    for name, episodes in report["episodes"].items():
        for entry in sorted({e["entry"] for e in episodes}):
            diff = np.array(
                [e["budget_removed_pct"] - bound[(e["entry"], e["seed"])] for e in episodes if e["entry"] == entry]
            )
            se = diff.std(ddof=1) / math.sqrt(len(diff)) if len(diff) > 1 else math.inf
            z = diff.mean() / se if se > 0 else (math.inf if diff.mean() > 0 else -math.inf)
            if z > Z_TOLERANCE:
                out.append((name, entry, float(z)))
    return out


def test_the_committed_board_row_means_are_below_the_bound_on_the_mean() -> None:
    """Each (row, entry) mean is over 20 seeds, so it can lie above the bound on its expectation by
    chance; under the bound, its paired difference is at or below 0 in expectation and its z
    above 4 has probability under 3.2e-5 (normal approximation), under 1 % over the board's 272
    (row, entry) cells. Overall (320 pairs), every row lies below the mean bound outright."""
    report = json.loads(BOARD.read_text())
    assert means_above(report) == []
    mean_bound = report["upper_bound"]["mean_bound"]["mean"][0]
    for episodes in report["episodes"].values():
        assert np.mean([e["budget_removed_pct"] for e in episodes]) < mean_bound
    # Not vacuous: a row whose episodes sit 3 points above the bound on one entry is caught.
    name = next(iter(report["episodes"]))
    bound = {(b["entry"], b["seed"]): b["mean_bound_pct"] for b in report["upper_bound"]["episodes"]}
    rng = np.random.default_rng(0)
    raised = [
        dict(e, budget_removed_pct=bound[(e["entry"], e["seed"])] + 3.0 + rng.normal(0.0, 1.0))
        if e["entry"] == "procedural_4uav"
        else e
        for e in report["episodes"][name]
    ]
    caught = means_above(dict(report, episodes={name: raised}))
    assert [(r, e) for r, e, _ in caught] == [(name, "procedural_4uav")]


# Two UAVs over one binary target whose class the engine draws from the prior [0.7, 0.3]; both
# start inside its reading region (their cones reach 0.5 + tan(0.5)·9.5 = 5.7 m across at 10 m up).
SKEWED = np.array([[0.9, 0.1], [0.3, 0.7]])
DRAWN = f"""
name = "mean_bound_by_hand"
num_classes = 2
max_steps = 40
dwell_time = 0.2
[[uavs]]
position = [10.0, 10.0, 10.0]
sensor = {{ kind = "table", matrix = {SKEWED.tolist()} }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[uavs]]
position = [12.0, 10.0, 10.0]
sensor = {{ kind = "table", matrix = {SKEWED.tolist()} }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[targets]]
position = [11.0, 10.0, 0.5]
prior = [0.7, 0.3]
"""


@pytest.mark.slow
def test_engine_episodes_average_to_the_pair_of_readings() -> None:
    # Both UAVs complete their readings in the same step, so the headline, read at step ends from 0
    # at the reset, is max(0, H(prior) − H(posterior of both)): never the belief after one of them.
    # Its expectation (summed here over the four reading pairs) is at or below the bound on the
    # mean, which also grants the best single reading. The engine's mean meeting it (4 standard
    # errors, 2.2 points, over 3000 seeds) checks that classes and readings are drawn as the bound
    # assumes: with the classes drawn uniformly instead it would be 48.8 %, not 52.2 %.
    import uav_info_env as uie
    from uav_info_env.benchmark import bound
    from uav_info_env.benchmark.play import run_episode

    prior = np.array([0.7, 0.3])
    joint = prior[:, None, None] * SKEWED[:, :, None] * SKEWED[:, None, :]
    mass = joint.sum(axis=0)
    pair = float((mass * np.maximum(0.0, entropy_bits(prior) - entropy_bits(joint / mass, axis=0))).sum())
    env = uie.parallel_env(scenario=uie.Scenario.from_toml(DRAWN), max_steps=40)
    b = bound.episode_bound(env, 0, 50.0)
    assert b["uavs_in_reach"] == [[0, 1]]
    assert b["mean_bound_bits"] == pytest.approx(bound_mean.expected_gain_exact(prior, [SKEWED, SKEWED]), abs=1e-12)
    assert pair <= b["mean_bound_bits"]
    headlines = np.array(
        [
            run_episode(env, uie.GreedyPolicy(env), seed, distance_budget=50.0)["budget_removed_pct"]
            for seed in range(3000)
        ]
    )
    env.close()
    se = headlines.std(ddof=1) / math.sqrt(len(headlines))
    assert headlines.mean() <= b["mean_bound_pct"] + 4 * se
    assert headlines.mean() == pytest.approx(100.0 * pair / float(entropy_bits(prior)), abs=4 * se)


def test_three_readers_of_a_fixed_class_fall_back_to_the_sure_value() -> None:
    # With the class fixed by the scenario the information argument does not apply: the sure
    # bound's value for the target is used (capped at the prior's entropy), nothing estimated.
    spec = {"kind": "table", "matrix": BSC.tolist()}
    parts = bound_mean.target_mean_bound(UNIFORM2, [(spec, BSC)] * 3, 1, 0.75)
    assert parts == {"bits": 0.75, "estimated_bits": 0.0}
    assert bound_mean.target_mean_bound(UNIFORM2, [(spec, BSC)] * 3, 2, 3.0)["bits"] == 1.0
    # Drawn from the prior, three table readers: the information bound (their sum, subadditivity)
    # plus the estimated rise.
    drawn = bound_mean.target_mean_bound(UNIFORM2, [(spec, BSC)] * 3, None, 1.0)
    assert drawn["bits"] == pytest.approx(min(1.0, 3 * (1.0 - h2(0.8)) + drawn["estimated_bits"]), abs=1e-12)
