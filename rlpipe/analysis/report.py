"""`rlpipe report RUN_DIR [RUN_DIR ...] [out=FOLDER] [episodes=N]`: a run's pictures and a
report.md that shows them.

Into ``RUN_DIR/report/`` (one run or sweep folder) or ``out=FOLDER``: learning curves (runs that
differ only in their seed drawn as their interquartile mean with its 95% interval), greedy
evaluation return and success rate, loss, epsilon, frames per second, and ``curves.csv`` with
the numbers behind them; for a finite world its Q-table and its values and greedy policy drawn
on the world; for the MuJoCo lander ``episodes`` greedy landings of the delivered policy (paths
coloured by thrust, touchdowns against the task's success limits) and a strip of frames from an
evaluation video. A search's folder (`rlpipe tune`) gets its own report (tuning.py). Every
input is checked before anything is written; the files are made in a temporary folder and
moved in only when all of them are done.
"""

from __future__ import annotations

import contextlib
import csv
import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from rlpipe.config import RlpipeError
from rlpipe.run.reading import load_run, run_folders
from rlpipe.run.worlds import FINITE_ENVS

from . import across_seeds, plots, sections, tuning
from .groups import Group, group_runs

DEFAULT_LANDINGS = 20
"""Greedy landings recorded for a lander run's pictures."""
REPORT_FOLDER = "report"
"""Where the report goes inside a run or sweep folder."""


def write_report(
    paths: Sequence[str | Path], out: str | Path | None = None, episodes: int = DEFAULT_LANDINGS
) -> Path:
    """Write the report of the runs behind ``paths`` (or of one search: analysis/tuning.py);
    returns the path of its report.md."""
    if len(paths) == 1 and tuning.is_tune_folder(paths[0]):
        target = output_folder(paths, out)
        with staged(target) as tmp:
            lines = tuning.tune_sections(Path(paths[0]).resolve(), tmp)
            (tmp / "report.md").write_text("\n".join(lines) + "\n")
        return target / "report.md"
    folders = run_folders(paths)
    target = output_folder(paths, out)
    runs = [load_run(folder) for folder in folders]
    groups = group_runs(runs)
    with staged(target) as tmp:
        lines = [f"# rlpipe report: {', '.join(g.label for g in groups)}", ""]
        lines += _runs_table(groups)
        lines += across_seeds.section(groups, tmp)
        lines += _curve_sections(groups, tmp)
        for g, group in enumerate(groups):
            lines += _run_sections(group, tmp, f"g{g}", episodes)
        (tmp / "report.md").write_text("\n".join(lines) + "\n")
    return target / "report.md"


def output_folder(paths: Sequence[str | Path], out: str | Path | None) -> Path:
    """``out``, or the report/ folder of the one run or sweep folder given."""
    if out is None:
        if len(paths) != 1:
            raise RlpipeError(
                f"{len(paths)} run folders need one output folder; allowed: out=FOLDER "
                "(or a single RUN_DIR, whose report goes into RUN_DIR/report)"
            )
        return Path(paths[0]) / REPORT_FOLDER
    target = Path(out)
    if target.exists() and not target.is_dir():
        raise RlpipeError(f"out={str(out)!r} is a file; allowed: a folder (new or existing)")
    return target


@contextlib.contextmanager
def staged(target: Path) -> Iterator[Path]:
    """A temporary folder beside ``target`` whose files move into ``target`` only if the block
    completes: a failed report leaves nothing behind."""
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
    except OSError as err:
        raise RlpipeError(f"cannot write the report to {str(target)!r}: {err.strerror}") from None
    try:
        yield tmp
        if not target.exists():
            os.replace(tmp, target)
            return
        for item in sorted(tmp.iterdir()):
            os.replace(item, target / item.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _runs_table(groups: Sequence[Group]) -> list[str]:
    lines = [
        "| curve | runs | frames | final test return | success rate | seconds | folders |",
        "|---|---|---|---|---|---|---|",
    ]
    for group in groups:
        summaries = [run.summary for run in group.runs]
        returns = _values(summaries, "eval/mean_return")
        if len(returns) > 1:
            ret = (
                f"{np.mean(returns):.2f} ± {np.std(returns, ddof=1):.2f} (sd over runs; IQM below)"
            )
        elif returns:
            spread = summaries[0].get("eval/std_return", float("nan"))
            episodes = summaries[0].get("eval/episodes", "?")
            ret = f"{returns[0]:.2f} ± {spread:.2f} (sd over {episodes} test episodes)"
        else:
            ret = "-"
        success = _values(summaries, "eval/success_rate")
        frames = _values(summaries, "train/frames")
        seconds = _values(summaries, "time/total_s")
        folders = ", ".join(f"`{run.path}`" for run in group.runs)
        lines.append(
            f"| {group.label} | {len(group.runs)} | {_mean(frames, '.0f')} | {ret} | "
            f"{_mean(success, '.0%')} | {_mean(seconds, '.1f')} | {folders} |"
        )
    missing = [run for group in groups for run in group.runs if run.source != "metrics.csv"]
    for run in missing:
        lines.append(f"\n`{run.path}` has no metrics.csv; its curves come from: {run.source}.")
    return [*lines, ""]


def _values(summaries: Sequence[dict], key: str) -> list[float]:
    return [float(s[key]) for s in summaries if isinstance(s.get(key), (int, float))]


def _mean(values: Sequence[float], fmt: str) -> str:
    return format(float(np.mean(values)), fmt) if values else "-"


def _curve_sections(groups: Sequence[Group], tmp: Path) -> list[str]:
    xlabel = plots.step_label(groups)
    several = any(len(g.runs) > 1 for g in groups)
    lines = ["## Learning curves", ""]
    if several:
        lines += [
            "Runs that differ only in their seed are drawn as their interquartile mean (on the "
            "steps all of them logged) with its 95% stratified bootstrap interval as the band.",
            "",
        ]
    rows = []
    for panel in plots.PANELS:
        if not plots.panel_columns(panel, groups):
            continue
        figure, ax = plots.new_figure()
        bands = plots.draw_panel(ax, panel, groups, xlabel)
        plots.save(figure, tmp / f"{panel.name}.png")
        lines += [f"### {panel.title}", "", f"![{panel.title}]({panel.name}.png)", ""]
        for (label, column), band in bands.items():
            for k, step in enumerate(band.steps):
                rows.append(
                    [label, column, step, band.center[k], band.low[k], band.high[k], band.runs]
                )
    if not rows:
        return [*lines, "No metrics were logged.", ""]
    with open(tmp / "curves.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["group", "metric", "step", "mean", "low", "high", "runs"])
        writer.writerows(rows)
    return [*lines, "The numbers behind the curves: [curves.csv](curves.csv).", ""]


def _run_sections(group: Group, tmp: Path, prefix: str, episodes: int) -> list[str]:
    """The pictures of one run of the group (its first: the curves already show the others)."""
    run = group.runs[0]
    env = run.cfg.env.name
    if env in FINITE_ENVS:
        body = sections.finite_world(run, tmp, prefix)
    elif env == "lander":
        body = sections.lander(run, tmp, prefix, episodes)
    else:
        return []
    note = [f"Pictures of the first of {len(group.runs)} runs.", ""] if len(group.runs) > 1 else []
    return [f"## {group.label}: `{run.path}`", "", *note, *body]
