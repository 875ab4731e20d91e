"""The statistics of the benchmark and the learning curves, in one place.

- `mean_ci`: the mean and the half-width of its 95 % Student-t confidence interval (scipy's
  t quantile).
- `iqm_ci`: the interquartile mean (IQM, the 25 % trimmed mean over every run of every
  task) with its 95 % stratified bootstrap confidence interval (runs resampled within each task),
  as rliable computes it (Agarwal et al., *Deep RL at the Edge of the Statistical Precipice*,
  NeurIPS 2021).
- `probability_of_improvement`: rliable's P(X > Y) (the Mann-Whitney U statistic over the
  runs of each task, averaged over tasks) with its stratified bootstrap CI. The statistic is
  computed in one numpy expression (`improvement`, tested equal to rliable's
  ``metrics.probability_of_improvement``, which calls scipy once per task and bootstrap
  replication: minutes for a leaderboard's pairs instead of a second).

Scores are given per task: a mapping ``{task: [score of each run]}`` (on the leaderboard a task
is a suite entry and a run a seed) or, for a single task, a plain sequence. Non-finite scores
are dropped; the bootstrap resamples a runs x tasks matrix, so a task with more runs than the
task with the fewest counts its first runs only. The bootstrap is seeded (``seed``; rliable's
``random_state`` does not reach its resampling, numpy's global generator does, so it is seeded
for the call and put back), so a table is reproducible. Finite scores give finite statistics:
the scores are scaled by a power of two (exact) before any sum, so values near the float range
do not overflow. Needs the ``stats`` extra (rliable, scipy).
"""

from __future__ import annotations

import argparse
import functools
import math
import sys
import warnings
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import ParameterError

Scores = Mapping[str, Sequence[float]] | Sequence[float]

REPS = 2000  # bootstrap replications (rliable's examples use 2,000 to 50,000)
SEED = 0
# A stratified bootstrap resamples the runs within each task: with one run a task has nothing to
# resample, so an interval needs this many runs in every task (below it, the point and NaN).
MIN_RUNS = 2


def power_of_two_scale(values: np.ndarray) -> float:
    """A power of two near the largest magnitude of ``values`` (1 when all are 0): dividing by it
    is exact, and the scaled values' sums cannot overflow."""
    largest = float(np.max(np.abs(values))) if values.size else 0.0
    if largest == 0.0 or not math.isfinite(largest):
        return 1.0
    return math.ldexp(1.0, math.frexp(largest)[1] - 1)


def _finite_float(x: float) -> float:
    """``x`` clipped to the float range: an interval wider than the largest float is reported
    at its largest, not as inf."""
    return float(np.clip(x, -sys.float_info.max, sys.float_info.max))


@functools.cache
def t_quantile(dof: int) -> float:
    """The Student-t 0.975 quantile at ``dof`` degrees of freedom (scipy)."""
    from scipy import stats

    return float(stats.t.ppf(0.975, dof))


def mean_ci(values: Sequence[float]) -> tuple[float, float]:
    """Mean and half-width of its 95 % Student-t confidence interval over the finite values
    (NaN, printed "n/a", for a single value: one episode has no spread to estimate)."""
    finite = np.array([v for v in values if math.isfinite(v)], dtype=float)
    if finite.size == 0:
        return math.nan, math.nan
    scale = power_of_two_scale(finite)
    scaled = finite / scale
    mean = float(scaled.mean()) * scale
    if finite.size < 2:
        return mean, math.nan
    sem = scaled.std(ddof=1) / math.sqrt(finite.size)
    return mean, _finite_float(float(t_quantile(finite.size - 1) * sem) * scale)


def score_matrix(scores: Scores) -> np.ndarray:
    """The (runs, tasks) matrix of ``scores``: non-finite values dropped, every task cut to the
    fewest runs of any task."""
    columns = list(scores.values()) if isinstance(scores, Mapping) else [scores]
    finite = [[float(v) for v in column if math.isfinite(v)] for column in columns]
    runs = min((len(c) for c in finite), default=0)
    return np.array([c[:runs] for c in finite], dtype=float).T.reshape(runs, len(finite))


def _interval(data: dict, func, reps: int, seed: int) -> tuple[float, float, float]:
    from rliable import library

    # rliable 1.2 draws its resampling indices from numpy's global generator (its random_state
    # reaches arch only): seed that one for this call, and put the caller's state back.
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            # arch deprecates the RandomState that rliable hands it; the numbers are the same.
            warnings.simplefilter("ignore", FutureWarning)
            points, intervals = library.get_interval_estimates(
                data, func, reps=reps, random_state=np.random.RandomState(seed)
            )
    finally:
        np.random.set_state(state)
    (point,), (interval,) = points.values(), intervals.values()
    lower, upper = np.ravel(interval)
    return float(np.squeeze(point)), float(lower), float(upper)


def iqm_ci(scores: Scores, reps: int = REPS, seed: int = SEED) -> tuple[float, float, float]:
    """(IQM, lower, upper): the interquartile mean of every run of every task and its 95 %
    stratified bootstrap CI (rliable). NaNs when there is no run; the interval is NaN with fewer
    than `MIN_RUNS` runs per task."""
    from rliable import metrics

    matrix = score_matrix(scores)
    if matrix.size == 0:
        return math.nan, math.nan, math.nan
    scale = power_of_two_scale(matrix)
    if matrix.shape[0] < MIN_RUNS:
        return float(metrics.aggregate_iqm(matrix / scale)) * scale, math.nan, math.nan
    point, lower, upper = _interval({"x": matrix / scale}, lambda x: np.array([metrics.aggregate_iqm(x)]), reps, seed)
    return point * scale, lower * scale, upper * scale


def improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) of two (runs, tasks) matrices: per task, the fraction of (run of x, run of y)
    pairs that x wins, ties counting half (Mann-Whitney U / (n m)), averaged over the tasks."""
    wins = x[:, None, :] > y[None, :, :]
    ties = x[:, None, :] == y[None, :, :]
    return float(np.mean(wins.mean(axis=(0, 1)) + 0.5 * ties.mean(axis=(0, 1))))


def probability_of_improvement(x: Scores, y: Scores, reps: int = REPS, seed: int = SEED) -> tuple[float, float, float]:
    """(P(X > Y), lower, upper): rliable's probability that a run of ``x`` scores above a run of
    ``y`` on the same task (ties count half), averaged over the tasks, with its 95 % stratified
    bootstrap CI. ``x`` and ``y`` name the same tasks (mappings) or are one task each."""
    if isinstance(x, Mapping) and isinstance(y, Mapping) and list(x) != list(y):
        raise ParameterError(f"x, y: the same tasks in the same order are needed, got {list(x)} and {list(y)}")
    mx, my = score_matrix(x), score_matrix(y)
    if mx.size == 0 or my.size == 0:
        return math.nan, math.nan, math.nan
    if min(mx.shape[0], my.shape[0]) < MIN_RUNS:
        return improvement(mx, my), math.nan, math.nan
    return _interval({"x, y": [mx, my]}, improvement, reps, seed)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description="Mean ± 95 % t-CI and IQM [95 % bootstrap CI] of the scores given (one task).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("scores", type=float, nargs="+", help="one score per run")
    parser.add_argument("--reps", type=int, default=REPS, help="bootstrap replications")
    args = parser.parse_args(argv)
    mean, half = mean_ci(args.scores)
    iqm, low, high = iqm_ci(args.scores, reps=args.reps)
    print(f"mean {mean:.4g} ± {half:.2g}, IQM {iqm:.4g} [{low:.4g}, {high:.4g}] over {len(args.scores)} runs")


if __name__ == "__main__":
    main()
