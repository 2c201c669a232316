"""Runs that differ only in their seed, put together: ``group_runs`` makes one curve of them, and
``iqm_band`` gives the interquartile mean of their curves with its interval (for `rlpipe report`
and the notebooks)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from rlpipe.run.reading import RunData

from .seeds import iqm_intervals

NOT_A_VARIANT = ("seed", "run_dir", "resume", "experiment", "logger")
"""Override keys (or their first part) that do not make runs different experiments: runs that
differ only in these are seeds of one curve."""


@dataclass
class Group:
    """Runs of one experiment and one set of overrides (seeds), drawn as one curve."""

    label: str
    runs: list[RunData] = field(default_factory=list)


@dataclass
class Band:
    """Several runs' curves on their common steps: the interquartile mean across runs with its
    95% stratified bootstrap interval (rliable); a single run's curve as it is."""

    steps: np.ndarray
    center: np.ndarray
    low: np.ndarray
    high: np.ndarray
    runs: int


def variant(run: RunData) -> tuple[str, ...]:
    """The run's overrides that make it a different experiment (not its seed or folder)."""
    kept = []
    for item in run.overrides:
        key = item.split("=", 1)[0].lstrip("+~")
        if key not in NOT_A_VARIANT and key.split(".")[0] not in NOT_A_VARIANT:
            kept.append(item)
    return tuple(sorted(kept))


def group_runs(runs: Sequence[RunData]) -> list[Group]:
    """Runs grouped by experiment and variant, in order of first appearance. A group's label is
    its experiment (when the runs are of several) and the overrides that set it apart from the
    other groups of its experiment."""
    groups: dict[tuple, Group] = {}
    for run in runs:
        key = (run.experiment, variant(run))
        groups.setdefault(key, Group(label="")).runs.append(run)
    experiments = list(dict.fromkeys(e for e, _ in groups))
    for experiment in experiments:
        mine = [(v, g) for (e, v), g in groups.items() if e == experiment]
        common = set.intersection(*(set(v) for v, _ in mine))
        for overrides, group in mine:
            parts = [experiment] if len(experiments) > 1 else []
            parts += [o for o in overrides if o not in common]
            group.label = " ".join(parts) or experiment
    return list(groups.values())


def iqm_band(curves: Sequence[tuple[np.ndarray, np.ndarray]]) -> Band:
    """The interquartile mean of several (steps, values) curves and its 95% stratified
    bootstrap interval (rliable, Agarwal et al. 2021), step by step.

    The curves are compared on the steps where all of them have data: the union of their steps
    within the latest first step and the earliest last step, each curve linearly interpolated
    there (seeds of a sweep log at the same steps, so nothing is interpolated for them; a run
    stopped early at its goal shortens the common range rather than biasing the curve).
    """
    curves = [(np.asarray(s, float), np.asarray(v, float)) for s, v in curves]
    curves = [(s[np.isfinite(v)], v[np.isfinite(v)]) for s, v in curves]
    curves = [(s, v) for s, v in curves if s.size]
    if not curves:
        empty = np.zeros(0)
        return Band(empty, empty, empty, empty, 0)
    if len(curves) == 1:
        steps, values = curves[0]
        return Band(steps, values, values, values, 1)
    start = max(s[0] for s, _ in curves)
    stop = min(s[-1] for s, _ in curves)
    steps = np.unique(np.concatenate([s[(s >= start) & (s <= stop)] for s, _ in curves]))
    stacked = np.stack([np.interp(steps, s, v) for s, v in curves])
    center, low, high = iqm_intervals(stacked)
    return Band(steps, center, low, high, len(curves))
