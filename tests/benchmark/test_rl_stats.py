"""uav_info_env.benchmark.stats, the benchmark's and the learning curves' statistics, against hand
computations on fixed samples: rliable's IQM and probability of improvement, the stratification
of its bootstrap, and scipy's Student-t interval."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rliable")

from uav_info_env.benchmark import stats as STATS  # noqa: E402

# Two tasks of 8 runs each.
SAMPLE = {"a": [1, 2, 3, 4, 5, 6, 7, 8], "b": [2, 3, 4, 5, 6, 7, 8, 100]}


def test_iqm_is_the_mean_of_the_middle_half_of_all_runs() -> None:
    # The 16 scores sorted: 1 2 2 3 | 3 4 4 5 5 6 6 7 | 7 8 8 100; the middle 8 sum to 40.
    iqm, low, high = STATS.iqm_ci(SAMPLE)
    assert iqm == 40 / 8
    assert low <= iqm <= high
    # The outlier 100 sits in the discarded quarter: the mean is pulled, the IQM is not.
    assert STATS.mean_ci(sum(SAMPLE.values(), []))[0] == pytest.approx(171 / 16)
    # One task as a plain sequence: 1..8, the middle four 3..6.
    assert STATS.iqm_ci(SAMPLE["a"])[0] == 4.5


def test_the_bootstrap_resamples_runs_within_each_task() -> None:
    # Every run of a task scores the same: a stratified bootstrap (runs resampled within each
    # task) redraws the same matrix every time, so the CI is the point; a bootstrap over the
    # pooled scores would not be.
    iqm, low, high = STATS.iqm_ci({"a": [1.0] * 6, "b": [5.0] * 6, "c": [9.0] * 6, "d": [2.0] * 6})
    assert (low, high) == (iqm, iqm) == (3.5, 3.5)
    # With spread within tasks the interval is wide, and seeded: the same twice, another seed
    # gives another interval.
    rng = np.random.default_rng(0)
    scores = {t: list(rng.normal(size=10)) for t in "abcd"}
    first = STATS.iqm_ci(scores, reps=500)
    assert first == STATS.iqm_ci(scores, reps=500) and first[1] < first[0] < first[2]
    assert STATS.iqm_ci(scores, reps=500, seed=1)[1:] != first[1:]


def test_probability_of_improvement_counts_winning_pairs_per_task() -> None:
    # Task a: 1, 2, 3 against 0, 2, 5 win 1 + (1 + tie 0.5) + 2 = 4.5 of 9 pairs;
    # task b: every run of x beats every run of y: 1. Averaged over tasks: 0.75.
    x = {"a": [1, 2, 3], "b": [10, 11, 12]}
    y = {"a": [0, 2, 5], "b": [0, 1, 2]}
    p, low, high = STATS.probability_of_improvement(x, y)
    assert p == pytest.approx(0.75)
    assert low <= p <= high <= 1.0
    assert STATS.probability_of_improvement(y, x)[0] == pytest.approx(0.25)
    with pytest.raises(ValueError, match="same tasks"):
        STATS.probability_of_improvement(x, {"b": y["b"], "a": y["a"]})


def test_the_vectorised_improvement_is_rliables() -> None:
    from rliable import metrics

    rng = np.random.default_rng(3)
    for runs_x, runs_y, tasks in [(5, 7, 3), (4, 4, 6), (1, 3, 2)]:
        # Integer scores: many ties; one task identical in both.
        x = rng.integers(0, 4, (runs_x, tasks)).astype(float)
        y = rng.integers(0, 4, (runs_y, tasks)).astype(float)
        if runs_x == runs_y:
            y[:, 0] = x[:, 0]
        assert STATS.improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y), abs=1e-12)


def test_mean_ci_is_the_student_t_interval_and_ragged_tasks_are_cut() -> None:
    # 1, 2, 3: mean 2, sd 1, t_{0.975, 2} = 4.303 (tables).
    mean, half = STATS.mean_ci([1.0, 2.0, 3.0, math.nan])
    assert mean == 2.0 and half == pytest.approx(4.303 / math.sqrt(3), rel=1e-4)
    assert math.isnan(STATS.mean_ci([2.0])[1])
    # Task b's extra runs (and a NaN) are left out: a 2 x 2 matrix.
    np.testing.assert_array_equal(STATS.score_matrix({"a": [1, math.nan, 2], "b": [3, 4, 5]}), [[1, 3], [2, 4]])
    assert all(math.isnan(v) for v in STATS.iqm_ci({"a": []}))


def test_finite_scores_near_the_float_range_give_finite_statistics() -> None:
    """The sums are taken over scores scaled by a power of two: no overflow to inf or NaN."""
    mean, half = STATS.mean_ci([1e308, 1e308])
    assert (mean, half) == (1e308, 0.0)
    assert STATS.mean_ci([1.7e308, 1.6e308, 1.5e308])[0] == pytest.approx(1.6e308, rel=1e-12)
    iqm, low, high = STATS.iqm_ci([1e308] * 4)
    assert (iqm, low, high) == (1e308, 1e308, 1e308)
    huge = {"a": [1e308, 1.5e308, 1.7e308], "b": [1.2e308, 1.4e308, 1.6e308]}
    assert all(np.isfinite(STATS.iqm_ci(huge)))
    # Ordinary scores are exactly what they were without the scaling.
    rng = np.random.default_rng(3)
    values = list(rng.normal(10.0, 4.0, size=40))
    assert STATS.mean_ci(values)[0] == float(np.mean(values))


def test_an_interval_needs_two_runs_in_every_task() -> None:
    """One run per task leaves a stratified bootstrap nothing to resample: the point, no interval."""
    iqm, low, high = STATS.iqm_ci({"a": [0.0], "b": [27.5], "c": [12.0], "d": [12.6]})
    assert iqm == pytest.approx((12.0 + 12.6) / 2) and np.isnan(low) and np.isnan(high)
    p, low, high = STATS.probability_of_improvement({"a": [1.0], "b": [2.0]}, {"a": [0.0], "b": [3.0]})
    assert p == 0.5 and np.isnan(low) and np.isnan(high)
