"""The read side of the run folder (its write side: folder.py): runs as arrays, for `rlpipe
report`, `rlpipe eval` and the notebooks.

``load_runs`` opens run folders and sweep folders (a sweep's ``sweep.json`` lists its runs ``0/``,
``1/``, ...), checking every folder before anything is read, so bad input ends with one line.
Metrics come from metrics.csv; a run without one (deleted, or copied without it) falls back to
its W&B offline files, read by wandb's own reader.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rlpipe.config import RlpipeError

from .folder import RunFolder
from .session import compose_resume
from .tracking import read_metrics_rows

RUN_FOLDER_HINT = "a run or sweep folder written by `rlpipe train`"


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


def run_folders(paths: Sequence[str | Path]) -> list[Path]:
    """The run folders behind ``paths`` (sweeps expanded), each checked to be a run folder."""
    if not paths:
        raise RlpipeError(f"no run folder given; allowed: one or more of {RUN_FOLDER_HINT}")
    found: list[Path] = []
    for given in paths:
        path = Path(given)
        if not path.is_dir():
            from .shipped import hint

            raise RlpipeError(
                f"run folder {str(given)!r} does not exist; allowed: {RUN_FOLDER_HINT}{hint()}"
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
        _, rows = read_metrics_rows(csv_path)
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
