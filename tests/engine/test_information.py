"""Sensor models, beliefs and information (eq. (3)-(7)) against the paper and a numpy reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference_information as ref
from hypothesis import given, settings
from hypothesis import strategies as st

import uav_info_env as uie

K = 256
PAPER_WIDE_V = 3.6741
PAPER_PRECISE_V = 0.3591


def test_wide_sensor_matches_paper_within_half_a_percent():
    v = uie.Belief().information_value(uie.SensorModel.gaussian(5.0))
    assert abs(v / PAPER_WIDE_V - 1) < 0.005


def test_wide_sensor_matches_numpy_discretisation():
    sensor = uie.SensorModel.gaussian(5.0, num_classes=64)
    expected = ref.gaussian_likelihood(5.0, 64)
    np.testing.assert_allclose(sensor.likelihood(), expected, rtol=0, atol=1e-13)
    np.testing.assert_array_equal(sensor.readings, np.arange(1, 65))


def test_precise_confined_sensor_matches_paper_within_one_percent():
    sensor = uie.SensorModel.range_limited(5, 25, 0.1, outside="confined")
    v = uie.Belief().information_value(sensor)
    assert abs(v / PAPER_PRECISE_V - 1) < 0.01


def _precise_reference_value(outside: str) -> float:
    """V of range_limited(5, 25, 0.1) derived independently from the definition.

    A class inside [5, 25] reads (to within 6e-7) itself; outside classes read uniformly over the
    variant's readings (or the out-of-range symbol). The reference builds that matrix with the
    unit-bin normal of the documented convention and computes eq. (7) by brute force.
    """
    inside = range(5, 26)
    if outside == "uniform":
        readings = list(range(1, K + 1))
    else:
        readings = list(range(5, 26))
    width = len(readings) + (outside == "symbol")
    matrix = np.zeros((K, width))
    for x in range(1, K + 1):
        if x in inside:
            row = [ref.normal_cdf((z + 0.5 - x) / 0.1) - ref.normal_cdf((z - 0.5 - x) / 0.1) for z in readings]
            matrix[x - 1, : len(readings)] = np.array(row) / sum(row)
        elif outside == "symbol":
            matrix[x - 1, -1] = 1.0
        else:
            matrix[x - 1, :] = 1.0 / width
    return ref.mutual_information(np.full(K, 1.0 / K), matrix)


@pytest.mark.parametrize(("outside", "about"), [("confined", 0.3603), ("uniform", 0.6125), ("symbol", 0.7696)])
def test_precise_sensor_variants_have_their_own_values(outside, about):
    sensor = uie.SensorModel.range_limited(5, 25, 0.1, outside=outside)
    v = uie.Belief().information_value(sensor)
    assert v == pytest.approx(_precise_reference_value(outside), abs=1e-9)
    assert v == pytest.approx(about, abs=5e-4)


def test_symbol_variant_labels_its_out_of_range_reading():
    sensor = uie.SensorModel.range_limited(5, 25, 0.1, outside="symbol")
    assert sensor.readings[-1] == uie.OUT_OF_RANGE_READING == 0
    assert sensor.sample(200, 0) == uie.OUT_OF_RANGE_READING


def test_ten_uniform_targets_hold_eighty_bits():
    assert sum(uie.Belief().entropy() for _ in range(10)) == pytest.approx(80.0, abs=1e-12)


def test_wide_reading_raises_the_precise_sensors_value():
    """Sec. V-B / Fig. 6: a wide reading of 15 (truth 19) puts mass in [5, 25]."""
    wide = uie.SensorModel.gaussian(5.0)
    precise = uie.SensorModel.range_limited(5, 25, 0.1)
    belief = uie.Belief()
    before = belief.information_value(precise)
    belief.update(15, wide)
    assert belief.map_class() == 15
    assert belief.information_value(precise) > 4 * before


def test_posterior_after_one_reading_matches_numpy():
    wide = uie.SensorModel.gaussian(5.0)
    belief = uie.Belief()
    gained = belief.update(15, wide)
    expected = ref.posterior(np.full(K, 1 / K), wide.likelihood(), 14)
    np.testing.assert_allclose(belief.probabilities, expected, rtol=0, atol=1e-15)
    assert gained == pytest.approx(8.0 - ref.entropy(expected), abs=1e-12)


def test_expected_entropy_per_class_matches_numpy():
    for sensor in (uie.SensorModel.gaussian(5.0), uie.SensorModel.range_limited(5, 25, 0.1)):
        got = uie.Belief().expected_entropy_per_class(sensor)
        want = ref.expected_entropy_per_class(np.full(K, 1 / K), sensor.likelihood())
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-11)


# ---- random priors, sensors and readings against the numpy reference (hypothesis) -------------


@st.composite
def problems(draw):
    k = draw(st.integers(2, 24))
    r = draw(st.integers(1, 24))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    matrix = rng.random((k, r)) ** 3 + 1e-300
    matrix /= matrix.sum(axis=1, keepdims=True)
    prior = rng.random(k) ** 4 + 1e-12
    prior /= prior.sum()
    column = draw(st.integers(0, r - 1))
    return prior, matrix, column


@settings(max_examples=200, deadline=None)
@given(problems())
def test_random_problems_agree_with_numpy(problem):
    prior, matrix, column = problem
    sensor = uie.SensorModel.table(matrix)
    belief = uie.Belief(prior)
    assert belief.entropy() == pytest.approx(ref.entropy(prior), abs=1e-12)
    assert belief.information_value(sensor) == pytest.approx(ref.mutual_information(prior, matrix), abs=1e-12)
    np.testing.assert_allclose(
        belief.expected_entropy_per_class(sensor),
        ref.expected_entropy_per_class(prior, matrix),
        rtol=0,
        atol=1e-12,
    )
    belief.update(int(sensor.readings[column]), sensor)
    np.testing.assert_allclose(belief.probabilities, ref.posterior(prior, matrix, column), rtol=0, atol=1e-12)


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 6), st.integers(0, 2**32 - 1))
def test_mixture_is_the_weighted_sum_of_its_modes(modes, seed):
    rng = np.random.default_rng(seed)
    mats = []
    for _ in range(modes):
        m = rng.random((8, 5))
        mats.append(m / m.sum(axis=1, keepdims=True))
    weights = rng.random(modes)
    weights /= weights.sum()
    mixed = uie.SensorModel.mixture([uie.SensorModel.table(m) for m in mats], weights)
    expected = sum(w * m for w, m in zip(weights, mats))
    np.testing.assert_allclose(mixed.likelihood(), expected, rtol=0, atol=1e-14)


# ---- sampling ---------------------------------------------------------------------------------


def test_samples_follow_the_likelihood_row():
    sensor = uie.SensorModel.gaussian(5.0)
    draws = sensor.sample(19, 123, size=100_000)
    counts = np.bincount(draws, minlength=K + 1)[1:]
    expected = sensor.likelihood()[18] * draws.size
    # Pearson chi-square over bins with enough mass; 99.9 % quantile for ~40 dof is about 73.
    mask = expected > 5
    chi2 = ((counts[mask] - expected[mask]) ** 2 / expected[mask]).sum()
    assert chi2 < 80, chi2
    assert abs(draws.mean() - 19) < 0.1


def test_sampling_is_seeded():
    sensor = uie.SensorModel.gaussian(5.0)
    a = sensor.sample(19, 7, size=50)
    np.testing.assert_array_equal(a, sensor.sample(19, 7, size=50))
    assert not np.array_equal(a, sensor.sample(19, 8, size=50))
    g1, g2 = np.random.default_rng(3), np.random.default_rng(3)
    assert sensor.sample(19, g1, size=10).tolist() == sensor.sample(19, g2, size=10).tolist()
    # A Generator advances, so consecutive calls with it differ.
    assert sensor.sample(19, g1, size=10).tolist() != sensor.sample(19, g1, size=10).tolist()


# ---- bad input --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: uie.SensorModel.gaussian(-1.0), "sigma"),
        (lambda: uie.SensorModel.gaussian(math.nan), "sigma"),
        (lambda: uie.SensorModel.gaussian(1.0, num_classes=1), "num_classes"),
        (lambda: uie.SensorModel.gaussian(1.0, num_classes=uie.MAX_CLASSES + 1), "num_classes"),
        (lambda: uie.SensorModel.range_limited(25, 5, 0.1), "hi"),
        (lambda: uie.SensorModel.range_limited(0, 5, 0.1), "lo"),
        (lambda: uie.SensorModel.range_limited(5, 25, 0.1, outside="sideways"), "outside"),
        (lambda: uie.SensorModel.table([[0.5, 0.5], [0.6, 0.6]]), "matrix[1]"),
        (lambda: uie.SensorModel.table([[1.5, -0.5], [0.5, 0.5]]), "matrix[0][1]"),
        (lambda: uie.SensorModel.table([[math.nan, 1.0], [0.5, 0.5]]), "matrix[0][0]"),
        (lambda: uie.Belief([0.5, -0.1, 0.6]), "prior[1]"),
        (lambda: uie.Belief([0.5, 0.6]), "prior"),
        (lambda: uie.Belief([0.5, 0.5], num_classes=3), "num_classes"),
        (lambda: uie.Belief().update(300, uie.SensorModel.gaussian(5.0)), "reading"),
        (lambda: uie.SensorModel.gaussian(5.0).sample(0, 1), "true_class"),
        (lambda: uie.SensorModel.gaussian(5.0).sample(1, "seed"), "rng_or_seed"),
        (
            lambda: uie.SensorModel.mixture([uie.SensorModel.gaussian(1.0, 8)], [0.5, 0.5]),
            "weights",
        ),
        (
            lambda: uie.SensorModel.mixture(
                [uie.SensorModel.gaussian(1.0, 8), uie.SensorModel.gaussian(1.0, 9)], [0.5, 0.5]
            ),
            "models[1]",
        ),
        (lambda: uie.Belief(num_classes=8).information_value(uie.SensorModel.gaussian(1, 9)), "sensor"),
    ],
)
def test_bad_input_raises_a_parameter_error_naming_the_field(call, field):
    with pytest.raises(uie.ParameterError) as info:
        call()
    assert str(info.value).startswith(field + ":"), str(info.value)
    assert isinstance(info.value, ValueError)


def test_impossible_reading_is_an_error_and_keeps_the_belief():
    sensor = uie.SensorModel.table([[1.0, 0.0], [1.0, 0.0]])
    belief = uie.Belief(num_classes=2)
    with pytest.raises(uie.ParameterError, match="impossible"):
        belief.update(2, sensor)
    np.testing.assert_array_equal(belief.probabilities, [0.5, 0.5])


def test_table_must_be_two_dimensional():
    with pytest.raises((ValueError, TypeError)):
        uie.SensorModel.table([0.5, 0.5])


def test_exception_hierarchy():
    for name in ("ParameterError", "ScenarioError", "ActionError", "StateError"):
        cls = getattr(uie, name)
        assert issubclass(cls, uie.UavInfoError)
    assert issubclass(uie.ParameterError, ValueError)
    assert issubclass(uie.StateError, RuntimeError)
    assert uie.ParameterError.__module__ == "uav_info_env"


def test_belief_copy_is_independent():
    wide = uie.SensorModel.gaussian(5.0)
    a = uie.Belief()
    b = a.copy()
    b.update(15, wide)
    assert a.entropy() == pytest.approx(8.0)
    assert b.entropy() < 8.0
