"""Learning-curve plots: one panel per kind of metric, one colour per group of runs.

Functions draw into a Matplotlib ``Axes`` the caller owns (a notebook's ``plt.subplots`` or the
report's ``new_figure``), so the same drawing serves both. Nothing here reads files or computes
anything a plot does not show: the curves come from ``rlpipe.run.reading`` and
``rlpipe.analysis.groups``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from rlpipe.algos.registry import ALGOS
from rlpipe.tabular.runs import DP

from .groups import Band, Group, iqm_band

COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
LINESTYLES = ("-", "--", ":", "-.")
DPI = 100


@dataclass(frozen=True)
class Panel:
    """One learning-curve figure: which columns it draws and how."""

    name: str
    """File name (without .png) and anchor in report.md."""
    title: str
    columns: tuple[str, ...]
    """Metric columns, drawn with one line style each; a name ending in "/" is a prefix."""
    ylabel: str
    log: bool = False
    """Logarithmic y axis (for errors that shrink by orders of magnitude)."""
    unit_range: bool = False
    """Fix the y axis to [0, 1] (rates)."""


PANELS = (
    Panel(
        "learning_curve",
        "Training return",
        ("train/episode_return", "train/return_last_100"),
        "return per episode",
    ),
    Panel("eval_return", "Greedy evaluation", ("eval/mean_return",), "mean return"),
    Panel(
        "success_rate",
        "Success rate",
        ("eval/success_rate", "train/success_rate"),
        "fraction of episodes",
        unit_range=True,
    ),
    Panel("loss", "Loss", ("loss/",), "loss"),
    Panel("td_error", "Mean TD error", ("train/td_error",), "|TD error|"),
    Panel("entropy", "Policy entropy", ("train/entropy",), "entropy (nats)"),
    Panel("epsilon", "Exploration (epsilon)", ("train/epsilon",), "epsilon", unit_range=True),
    Panel("fps", "Collection speed", ("time/fps",), "frames per second"),
    Panel("dp_delta", "Largest value change per sweep", ("train/delta",), "max |dV|", log=True),
    Panel(
        "distance_to_dp",
        "Distance to the dynamic-programming answer",
        ("train/q_max_error", "train/v_max_error"),
        "max error",
        log=True,
    ),
)


def new_figure(width: float = 6.4, height: float = 3.6, **subplots) -> tuple[Figure, object]:
    """A figure and its axes, without pyplot (no global state, works with any backend)."""
    figure = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    return figure, figure.subplots(**subplots)


def save(figure: Figure, path: Path) -> Path:
    figure.savefig(path, dpi=DPI)
    return path


def panel_columns(panel: Panel, groups: Sequence[Group]) -> list[str]:
    """The panel's columns that some run of ``groups`` holds a value of (prefixes expanded)."""
    present = {
        name
        for group in groups
        for run in group.runs
        for name, values in run.metrics.items()
        if np.isfinite(values).any()
    }
    found = []
    for column in panel.columns:
        if column.endswith("/"):
            found += sorted(name for name in present if name.startswith(column))
        elif column in present:
            found.append(column)
    return found


def group_band(group: Group, column: str) -> Band:
    """The IQM and its interval of ``column`` over the runs of ``group``."""
    return iqm_band([c for c in (run.curve(column) for run in group.runs) if c is not None])


def draw_band(ax: Axes, band: Band, label: str, color: str, linestyle: str = "-") -> None:
    """The IQM as a line (a marker where there are few points) and its interval as a shade."""
    if not band.steps.size:
        return
    marker = "o" if band.steps.size <= 12 else None
    suffix = f" (IQM of {band.runs}, 95% CI)" if band.runs > 1 else ""
    ax.plot(
        band.steps,
        band.center,
        color=color,
        linestyle=linestyle,
        marker=marker,
        markersize=3,
        label=label + suffix,
    )
    if band.runs > 1:
        ax.fill_between(band.steps, band.low, band.high, color=color, alpha=0.2, linewidth=0)


def draw_panel(
    ax: Axes, panel: Panel, groups: Sequence[Group], xlabel: str = "frames"
) -> dict[tuple[str, str], Band]:
    """Draw ``panel`` for every group; returns the bands drawn, by (group label, column)."""
    bands = {}
    columns = panel_columns(panel, groups)
    for g, group in enumerate(groups):
        for c, column in enumerate(columns):
            band = group_band(group, column)
            if not band.steps.size:
                continue
            label = column if len(groups) == 1 else f"{group.label}: {column}"
            style = LINESTYLES[c % len(LINESTYLES)]
            draw_band(ax, band, label, COLORS[g % len(COLORS)], style)
            bands[(group.label, column)] = band
    positive = all((band.low > 0).all() for band in bands.values())
    if panel.log and bands and positive:
        ax.set_yscale("log")
    if panel.unit_range:
        ax.set_ylim(-0.02, 1.02)
    ax.set_title(panel.title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(panel.ylabel)
    ax.grid(alpha=0.3)
    if bands:
        ax.legend(fontsize="small")
    return bands


def panel(name: str) -> Panel:
    """The panel called ``name`` (see PANELS)."""
    return next(p for p in PANELS if p.name == name)


def step_label(groups: Sequence[Group]) -> str:
    """What the step axis counts: frames, or sweeps for dynamic programming (no frames)."""
    dp = [ALGOS[run.cfg.algo.name] is DP for group in groups for run in group.runs]
    if dp and all(dp):
        return "sweep"
    return "frames" if not any(dp) else "frames (sweeps for dynamic programming)"
