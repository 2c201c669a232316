"""Statistics across seeds, by rliable's methods (Agarwal et al. 2021, "Deep RL at the edge of the
statistical precipice"): the interquartile mean with its 95% stratified bootstrap interval, the
performance profile (the share of runs scoring above each threshold) and the probability of
improvement of one group over another. Each run (seed) contributes its final test score.

The bootstraps draw from a fixed seed: the same runs give the same intervals, whatever state
NumPy's global generator is in (rliable's stratified bootstrap draws its indices from the global
generator whatever ``random_state`` it is given, so each estimate seeds it and restores it after).
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator, Sequence

import numpy as np
from rliable import library as rly
from rliable import metrics

CONFIDENCE = 0.95
RESAMPLES = 2000
BOOTSTRAP_SEED = 0


@contextlib.contextmanager
def _fixed_global_generator() -> Iterator[None]:
    """NumPy's global generator seeded with BOOTSTRAP_SEED inside, as it was outside."""
    saved = np.random.get_state()  # noqa: NPY002 - rliable draws from the global generator
    try:
        with warnings.catch_warnings():  # arch, under rliable, announces a change of its RNG API
            warnings.simplefilter("ignore", FutureWarning)
            np.random.seed(BOOTSTRAP_SEED)  # noqa: NPY002
            yield
    finally:
        np.random.set_state(saved)  # noqa: NPY002


def _estimates(table: dict, func) -> tuple[dict, dict]:
    with _fixed_global_generator():
        return rly.get_interval_estimates(
            table,
            func,
            reps=RESAMPLES,
            confidence_interval_size=CONFIDENCE,
            random_state=np.random.RandomState(BOOTSTRAP_SEED),  # noqa: NPY002 - rliable's API
        )


def iqm_interval(scores: Sequence[float]) -> tuple[float, float, float]:
    """(IQM, low, high) of per-seed scores (one task, the seeds as its runs)."""
    table = {"runs": np.asarray(scores, dtype=float).reshape(-1, 1)}
    point, interval = _estimates(table, lambda x: np.array([metrics.aggregate_iqm(x)]))
    return float(point["runs"][0]), float(interval["runs"][0, 0]), float(interval["runs"][1, 0])


def iqm_intervals(stacked: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``stacked`` [runs, steps]: the IQM over runs and its 95% interval (each
    step a task of rliable's stratified bootstrap: a pointwise band)."""
    stacked = np.asarray(stacked, dtype=float)

    def per_step(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_iqm(x[:, [j]]) for j in range(x.shape[1])])

    point, interval = _estimates({"runs": stacked}, per_step)
    return point["runs"], interval["runs"][0], interval["runs"][1]


def probability_of_improvement(
    x: Sequence[float], y: Sequence[float]
) -> tuple[float, float, float]:
    """P(X > Y): the chance that a run of group x scores above a run of group y (ties count
    half), with its 95% stratified bootstrap interval."""
    pair = {"x,y": (np.asarray(x, float).reshape(-1, 1), np.asarray(y, float).reshape(-1, 1))}
    point, interval = _estimates(pair, metrics.probability_of_improvement)
    low, high = np.asarray(interval["x,y"]).reshape(-1)
    return float(point["x,y"]), float(low), float(high)


def performance_profile(
    groups: dict[str, Sequence[float]], thresholds: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Per group: the share of its runs scoring above each threshold, and its 95% interval
    ([2, thresholds])."""
    table = {name: np.asarray(v, float).reshape(-1, 1) for name, v in groups.items()}
    with _fixed_global_generator():
        return rly.create_performance_profile(table, thresholds, reps=RESAMPLES)
