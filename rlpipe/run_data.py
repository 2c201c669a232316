"""The read side of the run folder (rlpipe/runs.py): runs as arrays, for `rlpipe report` and the
notebooks.

``load_runs`` opens run folders and sweep folders (a sweep's ``sweep.json`` lists its runs ``0/``,
``1/``, ...), checking every folder before anything is read, so bad input ends with one line.
Metrics come from metrics.csv; a run without one (deleted, or copied without it) falls back to
its W&B offline files, read by wandb's own reader. ``group_runs`` puts runs that differ only in
their seed together, and ``mean_band`` gives the mean and the spread of their curves.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rlpipe.config import RlpipeError
from rlpipe.runs import RunFolder

RUN_FOLDER_HINT = "a run or sweep folder written by `rlpipe train`"
NOT_A_VARIANT = ("seed", "run_dir", "resume", "experiment", "logger")
"""Override keys (or their first part) that do not make runs different experiments: runs that
differ only in these are seeds of one curve."""


@dataclass
class RunData:
    """One run folder, read: its config, overrides, metrics and summary."""

    path: Path
    experiment: str
    cfg: Any
    """The typed config (rlpipe.config.RunConfig), as `rlpipe eval` re-creates it."""
    overrides: list[str]
    metrics: dict[str, np.ndarray]
    """Column -> float array over the logged rows (NaN where a row has no value); "step" too."""
    summary: dict[str, Any]
    source: str
    """Where the metrics came from: "metrics.csv", "wandb" or "none"."""

    def curve(self, column: str) -> tuple[np.ndarray, np.ndarray] | None:
        """(steps, values) of the rows that hold ``column``; None if no row does."""
        if column not in self.metrics:
            return None
        values = self.metrics[column]
        keep = np.isfinite(values)
        if not keep.any():
            return None
        return self.metrics["step"][keep], values[keep]


@dataclass
class Group:
    """Runs of one experiment and one set of overrides (seeds), drawn as one curve."""

    label: str
    runs: list[RunData] = field(default_factory=list)


@dataclass
class Band:
    """Mean of several runs' curves on their common steps, with mean -/+ one standard deviation
    across runs (ddof=1; no spread for a single run)."""

    steps: np.ndarray
    mean: np.ndarray
    low: np.ndarray
    high: np.ndarray
    runs: int


def run_folders(paths: Sequence[str | Path]) -> list[Path]:
    """The run folders behind ``paths`` (sweeps expanded), each checked to be a run folder."""
    if not paths:
        raise RlpipeError(f"no run folder given; allowed: one or more of {RUN_FOLDER_HINT}")
    found: list[Path] = []
    for given in paths:
        path = Path(given)
        if not path.is_dir():
            raise RlpipeError(
                f"run folder {str(given)!r} does not exist; allowed: {RUN_FOLDER_HINT}"
            )
        if (path / "sweep.json").is_file():
            found += _sweep_runs(path)
            continue
        if not (path / "config.yaml").is_file() or not (path / "run.json").is_file():
            raise RlpipeError(
                f"{str(given)!r} is not a run folder (no config.yaml and run.json, no "
                f"sweep.json); allowed: {RUN_FOLDER_HINT}"
            )
        RunFolder.open(path)  # checks run.json
        found.append(path)
    return found


def _sweep_runs(path: Path) -> list[Path]:
    try:
        jobs = json.loads((path / "sweep.json").read_text())["jobs"]
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError):
        raise RlpipeError(f"sweep folder {str(path)!r}: sweep.json is corrupt") from None
    # A job's run_dir was written relative to where the sweep ran; its name is its index here.
    runs = [path / Path(job["run_dir"]).name for job in jobs]
    runs = [run for run in runs if (run / "config.yaml").is_file()]
    if not runs:
        raise RlpipeError(
            f"sweep folder {str(path)!r} holds no finished run yet; allowed: {RUN_FOLDER_HINT}"
        )
    return runs


def load_runs(paths: Sequence[str | Path]) -> list[RunData]:
    """Every run behind ``paths`` (run or sweep folders), read."""
    return [load_run(path) for path in run_folders(paths)]


def load_run(path: str | Path) -> RunData:
    """One run folder, read (see RunData)."""
    from rlpipe.session import compose_resume

    run = RunFolder.open(path)
    composed = compose_resume(str(path), [])
    metrics, source = read_metrics(run.path)
    return RunData(
        path=run.path,
        experiment=composed.experiment,
        cfg=composed.cfg,
        overrides=list(run.meta().get("overrides", [])),
        metrics=metrics,
        summary=run.read_summary(),
        source=source,
    )


def read_metrics(run_dir: Path) -> tuple[dict[str, np.ndarray], str]:
    """The run's metrics as columns, from metrics.csv or else from its W&B offline files."""
    csv_path = RunFolder(run_dir).metrics
    if csv_path.is_file():
        with open(csv_path, newline="") as handle:
            rows = list(csv.DictReader(handle))
        return _with_final_evaluation(_columns(rows)), "metrics.csv"
    offline = sorted((run_dir / "wandb").glob("offline-run-*"))
    if offline:
        return _with_final_evaluation(_columns(wandb_history(offline[-1]))), "wandb"
    return {"step": np.zeros(0)}, "none"


def _with_final_evaluation(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The final evaluation (logged as final/*) becomes the evaluation curve's (eval/*) point
    at its step, unless an evaluation during training was logged at that same step."""
    for name in [n for n in columns if n.startswith("final/")]:
        final, key = columns[name], "eval/" + name.removeprefix("final/")
        during = columns.get(key, np.full_like(final, np.nan))
        columns[key] = np.where(np.isfinite(during), during, final)
    return columns


def evaluation_video(run_dir: Path) -> Path | None:
    """The run's first final-evaluation video, else its newest one in videos/, else the copy
    in its W&B files."""
    if (run_dir / "videos" / "final-0.mp4").is_file():
        return run_dir / "videos" / "final-0.mp4"
    found = sorted((run_dir / "videos").glob("*.mp4"), key=lambda p: p.stat().st_mtime)
    if not found:
        found = sorted((run_dir / "wandb").glob("offline-run-*/files/media/videos/**/*.mp4"))
    return found[-1] if found else None


def wandb_history(offline_run: Path) -> list[dict[str, Any]]:
    """The logged rows of a W&B offline run (``wandb leet inspect --json``, wandb's reader)."""
    exe = Path(sys.executable).with_name("wandb")
    try:
        out = subprocess.run(
            [str(exe), "leet", "inspect", "--json", str(offline_run)],
            capture_output=True,
            text=True,
            check=True,
            timeout=300,
        ).stdout
    except (OSError, subprocess.SubprocessError) as err:
        raise RlpipeError(f"cannot read the W&B files in {str(offline_run)!r}: {err}") from None
    rows = []
    for line in out.splitlines():
        record = json.loads(line) if line.startswith("{") else {}
        if record.get("type") == "history":
            item = record["history"]["item"]
            row = {k: v for k, v in item.items() if not k.startswith("_")}
            rows.append({**row, "step": record["history"]["step"]["num"]})
    return rows


def _columns(rows: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    names = list(dict.fromkeys(name for row in rows for name in row))
    columns = {}
    for name in names:
        values = [_number(row.get(name)) for row in rows]
        if name == "step" or any(math.isfinite(v) for v in values):
            columns[name] = np.array(values, dtype=float)
    columns.setdefault("step", np.zeros(0))
    order = np.argsort(columns["step"], kind="stable")
    return {name: values[order] for name, values in columns.items()}


def _number(value: Any) -> float:
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, (int, float)):
        return float(value)
    try:
        return float(value)
    except (TypeError, ValueError):  # "" in the CSV; media entries in W&B history
        return math.nan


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


def mean_band(curves: Sequence[tuple[np.ndarray, np.ndarray]]) -> Band:
    """The mean of several (steps, values) curves and its band (see Band).

    The curves are compared on the steps where all of them have data: the union of their steps
    within the latest first step and the earliest last step, each curve linearly interpolated
    there (seeds of a sweep log at the same steps, so nothing is interpolated for them; a run
    stopped early at its goal shortens the common range rather than biasing the mean).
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
    mean = stacked.mean(axis=0)
    spread = stacked.std(axis=0, ddof=1)
    return Band(steps, mean, mean - spread, mean + spread, len(curves))
