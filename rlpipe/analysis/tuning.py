"""`rlpipe report TUNE_DIR`: a search's trials, read from its Optuna study and run folders.

Into ``TUNE_DIR/report/`` (or ``out=FOLDER``): the trials as a table (best first), the
objective against the trial number (completed, pruned and failed trials apart, the best so far
as a line), Optuna's parameter importances (PED-ANOVA, its default evaluator) and the
validation curves of the best trials drawn over all the others. The drawing functions take an
``Axes``, so a notebook cell can draw the same pictures.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import optuna
from matplotlib.axes import Axes

from rlpipe.config import RlpipeError
from rlpipe.run.reading import RunData, load_run
from rlpipe.scale.tune import load_study, read_meta
from rlpipe.scale.tune_results import best_trial, trial_rows

from . import plots

BEST_CURVES = 3
"""The best completed trials whose validation curves the report draws in colour."""
MARKERS = {"complete": "o", "pruned": "x", "fail": "v", "cut_off": "v"}


def is_tune_folder(path: str | Path) -> bool:
    return (Path(path) / "tune.json").is_file()


def trials_of(root: Path) -> tuple[dict, optuna.Study, list[dict[str, Any]]]:
    """(tune.json, the study, one row per trial) of a tune folder."""
    meta = read_meta(root)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = load_study(root, meta)
    rows = trial_rows(study, list(meta["space"]))
    if not rows:
        raise RlpipeError(f"tune folder {str(root)!r} has no trial yet; allowed: a search that ran")
    return meta, study, rows


def draw_objective(ax: Axes, rows: Sequence[dict[str, Any]]) -> None:
    """Each trial's objective (a pruned trial's last reported value) against its number, by
    state, and the best completed objective so far."""
    for state, marker in MARKERS.items():
        mine = [r for r in rows if r["state"] == state and r["objective"] != ""]
        if mine:
            ax.scatter(
                [r["number"] for r in mine],
                [r["objective"] for r in mine],
                marker=marker,
                label=state,
            )
    done = [r for r in rows if r["state"] == "complete"]
    if done:
        best = np.maximum.accumulate([r["objective"] for r in done])
        ax.step([r["number"] for r in done], best, where="post", color="k", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective (best validation score)")
    ax.legend(loc="best", fontsize="small")


def draw_importances(ax: Axes, importances: dict[str, float]) -> None:
    names = list(importances)[::-1]
    ax.barh(names, [importances[n] for n in names])
    ax.set_xlabel("importance (PED-ANOVA, normalised)")


def draw_curves(ax: Axes, runs: dict[int, RunData], best: Sequence[int], column: str) -> None:
    """``column`` against frames for every trial, the ``best`` trials in colour."""
    for number, run in runs.items():
        curve = run.curve(column)
        if curve is None:
            continue
        if number in best:
            color = plots.COLORS[best.index(number) % len(plots.COLORS)]
            ax.plot(*curve, marker=".", color=color, label=f"trial {number}", zorder=3)
        else:
            ax.plot(*curve, color="0.75", linewidth=1, marker=".")
    ax.set_xlabel("frames")
    ax.set_ylabel(column)
    ax.legend(loc="best", fontsize="small")


def importances_of(study: optuna.Study) -> tuple[dict[str, float], str | None]:
    """Optuna's parameter importances, or why there are none (too few completed trials)."""
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(done) < 2:
        return {}, f"{len(done)} completed trial(s): importances need at least 2"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            found = optuna.importance.get_param_importances(study)
        except (ValueError, RuntimeError, ZeroDivisionError) as err:
            return {}, f"Optuna could not compute them ({err})"
    notes = "; ".join(dict.fromkeys(str(w.message) for w in caught))
    return found, notes or None


def tune_sections(root: Path, tmp: Path) -> list[str]:
    """The report.md lines and pictures (written into ``tmp``) of one search."""
    meta, study, rows = trials_of(root)
    space = list(meta["space"])
    ranked = sorted(rows, key=lambda r: (r["objective"] == "", -(r["objective"] or 0)))
    lines = [
        f"# rlpipe tune report: {meta['experiment']} ({len(rows)} trials)",
        "",
        f"Search folder `{root}`; fixed overrides: `{' '.join(meta['fixed']) or '-'}`; pruner "
        f"{meta['options']['pruner']}. The objective is each trial's best validation score "
        "(rlpipe/scale/tune_trials.py, `objective`); test episodes decide nothing.",
        "",
        "| trial | state | objective | mean return | success rate | best at frames | "
        + " | ".join(space)
        + " |",
        "|" + "---|" * (6 + len(space)),
    ]
    for r in ranked:
        cells = [r[k] for k in ("number", "state", "objective", "mean_return", "success_rate")]
        cells += [r["best_frames"], *(r[k] for k in space)]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    figure, ax = plots.new_figure()
    draw_objective(ax, rows)
    plots.save(figure, tmp / "objective.png")
    lines += ["", "## Objective by trial", "", "![objective](objective.png)", ""]
    importances, why = importances_of(study)
    lines += ["## Parameter importances", ""]
    if importances:
        figure, ax = plots.new_figure()
        draw_importances(ax, importances)
        plots.save(figure, tmp / "importances.png")
        lines += ["![importances](importances.png)", ""]
        lines += [f"- `{k}`: {v:.3f}" for k, v in importances.items()] + [""]
        lines += [f"Optuna's note: {why}", ""] if why else []
    else:
        lines += [f"None: {why}.", ""]
    lines += _curve_section(root, rows, study, tmp)
    return lines


def _curve_section(
    root: Path, rows: list[dict[str, Any]], study: optuna.Study, tmp: Path
) -> list[str]:
    runs = {}
    for r in rows:
        path = Path(str(r["run_dir"]))
        if (path / "run.json").is_file() and (path / "config.yaml").is_file():
            runs[int(r["number"])] = load_run(path)
    done = sorted(
        (r for r in rows if r["state"] == "complete"), key=lambda r: -float(r["objective"])
    )
    best = [int(r["number"]) for r in done[:BEST_CURVES]]
    lines = ["## Validation curves of the best trials", ""]
    if not best:
        return [*lines, "No trial completed yet.", ""]
    for column in ("eval/mean_return", "eval/success_rate"):
        if not any(run.curve(column) is not None for run in runs.values()):
            continue
        name = column.split("/")[1]
        figure, ax = plots.new_figure()
        draw_curves(ax, runs, best, column)
        plots.save(figure, tmp / f"best_{name}.png")
        lines += [f"![{column}](best_{name}.png)", ""]
    winner = best_trial(study)
    if winner is not None:
        lines += [f"Best trial {winner.number}: `rlpipe train preset={root / 'best.yaml'}`.", ""]
    return lines


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value) if value != "" else "-"
