"""The report's section over the seeds of a group: each seed's final test figures with their
intervals, the mean and standard deviation, the interquartile mean with its 95% stratified
bootstrap interval, a performance profile, and for two groups the probability of improvement
(rliable's methods: seeds.py)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import plots, seeds
from .groups import Group

PROFILE_THRESHOLDS = 101
"""Points of the performance profile's threshold axis."""


def section(groups: Sequence[Group], folder: Path) -> list[str]:
    """report.md lines (and performance_profile.png in ``folder``) for the groups of 2+ runs."""
    several = [g for g in groups if len(_scores(g, "eval/mean_return")) > 1]
    if not several:
        return []
    lines = [
        "## Across seeds",
        "",
        "Each run's final evaluation: the delivered policy on its test episodes (95% intervals: "
        "bootstrap for the mean return, Wilson for the success rate). Across runs: the "
        "interquartile mean with its 95% stratified bootstrap interval (rliable).",
        "",
    ]
    for group in several:
        lines += _group_lines(group)
    lines += _profile(several, folder)
    if len(several) == 2:
        lines += _improvement(*several)
    return lines


def _scores(group: Group, key: str) -> list[float]:
    values = [run.summary.get(key) for run in group.runs]
    return [float(v) for v in values if isinstance(v, (int, float))]


def _interval(summary: dict, key: str, fmt: str) -> str:
    if key not in summary:
        return "-"
    low, high = summary.get(f"{key}_low"), summary.get(f"{key}_high")
    text = format(summary[key], fmt)
    return text + (f" [{low:{fmt}}, {high:{fmt}}]" if low is not None else "")


def _group_lines(group: Group) -> list[str]:
    lines = [
        f"### {group.label}",
        "",
        "| seed | mean return | success rate | test episodes | delivered | goal confirmed at |",
        "|---|---|---|---|---|---|",
    ]
    for run in group.runs:
        s = run.summary
        delivered = f"{s.get('delivered/kind', '-')} ({int(s.get('delivered/frames', 0)):,})"
        goal = f"{int(s['goal/frames']):,}" if "goal/frames" in s else "not confirmed"
        lines.append(
            f"| {run.cfg.seed} | {_interval(s, 'eval/mean_return', '.1f')} | "
            f"{_interval(s, 'eval/success_rate', '.1%')} | {s.get('eval/episodes', '-')} | "
            f"{delivered} | {goal} |"
        )
    lines.append("")
    for key, fmt, name in (
        ("eval/mean_return", ".1f", "Mean return"),
        ("eval/success_rate", ".1%", "Success rate"),
    ):
        values = _scores(group, key)
        if len(values) > 1:
            iqm, low, high = seeds.iqm_interval(values)
            lines.append(
                f"{name} over {len(values)} seeds: mean {np.mean(values):{fmt}} (sd "
                f"{np.std(values, ddof=1):{fmt}}), IQM {iqm:{fmt}} [{low:{fmt}}, {high:{fmt}}]."
            )
    confirmed = sum("goal/frames" in run.summary for run in group.runs)
    return [*lines, f"Goal confirmed on {confirmed} of {len(group.runs)} seeds.", ""]


def _profile(groups: Sequence[Group], folder: Path) -> list[str]:
    table = {g.label: _scores(g, "eval/mean_return") for g in groups}
    everything = np.concatenate([np.asarray(v) for v in table.values()])
    thresholds = np.linspace(everything.min(), everything.max(), PROFILE_THRESHOLDS)
    profiles, intervals = seeds.performance_profile(table, thresholds)
    figure, ax = plots.new_figure(6.4, 3.6)
    for k, (label, profile) in enumerate(profiles.items()):
        color = plots.COLORS[k % len(plots.COLORS)]
        ax.plot(thresholds, profile, color=color, label=label)
        ax.fill_between(thresholds, *intervals[label], color=color, alpha=0.2, linewidth=0)
    ax.set_xlabel("final mean return on test episodes (threshold)")
    ax.set_ylabel("fraction of runs above")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("Performance profile (95% stratified bootstrap band)")
    plots.save(figure, folder / "performance_profile.png")
    return ["![performance profile](performance_profile.png)", ""]


def _improvement(a: Group, b: Group) -> list[str]:
    x, y = _scores(a, "eval/mean_return"), _scores(b, "eval/mean_return")
    p, low, high = seeds.probability_of_improvement(x, y)
    return [
        f"Probability of improvement, P({a.label} > {b.label}) on the final mean return: "
        f"{p:.2f} [{low:.2f}, {high:.2f}].",
        "",
    ]
