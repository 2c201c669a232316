"""One metrics scheme for every run: metrics.csv always, W&B beside it, and a progress bar.

Metric names are `train/*`, `loss/*`, `eval/*`, `time/*`; the step is environment frames
collected. W&B is best effort: a W&B failure is reported once and never stops training.
"""

from __future__ import annotations

import csv
import math
import os
import sys
import time
import warnings
from typing import Any

from tqdm import tqdm

from rlpipe.config import LoggerConfig, RlpipeError

from .fileio import atomic_open, unwritable
from .folder import RunFolder


def corrupt_metrics(path, why: str) -> RlpipeError:
    return RlpipeError(
        f"run folder {str(path.parent)!r}: metrics.csv is corrupt ({why}); allowed: the "
        "metrics.csv `rlpipe train` writes (without one, the curves come from the W&B files)"
    )


def read_metrics_rows(path) -> tuple[list[str], list[dict[str, Any]]]:
    """metrics.csv's header and rows, checked: readable text, a step column, as many fields per
    row as the header names, and a number in every step."""
    try:
        with open(path, newline="") as handle:
            reader = csv.DictReader(handle)
            rows = list(reader)
            header = list(reader.fieldnames or [])
    except (UnicodeDecodeError, csv.Error) as err:
        raise corrupt_metrics(path, f"not a CSV file: {err}") from None
    if rows and "step" not in header:
        raise corrupt_metrics(path, "no step column")
    for line, row in enumerate(rows, start=2):
        if None in row:
            raise corrupt_metrics(path, f"line {line} has more fields than the header")
        if None in row.values():  # rlpipe writes every field, empty where a row has no value
            raise corrupt_metrics(path, f"line {line} has fewer fields than the header")
        try:
            if not math.isfinite(float(row["step"])):
                raise ValueError
        except (TypeError, ValueError):
            raise corrupt_metrics(path, f"line {line}: a step that is not a number") from None
    return header, rows


class MetricsCSV:
    """metrics.csv: one row per logging step; a new metric name rewrites the header once."""

    def __init__(self, path, resume_step: int | None = None):
        self.path = path
        self.columns: list[str] = ["step"]
        self.rows: list[dict[str, Any]] = []
        if path.exists():
            header, rows = read_metrics_rows(path)
            self.columns = header or ["step"]
            self.rows = [
                r for r in rows if resume_step is None or int(float(r["step"])) <= resume_step
            ]
            self._rewrite()

    def append(self, row: dict[str, Any]) -> None:
        """Add a row; a second row at the last row's step merges into it."""
        new = [k for k in row if k not in self.columns]
        if self.rows and int(float(self.rows[-1]["step"])) == int(row["step"]):
            self.rows[-1] = {**self.rows[-1], **row}
            self.columns += new
            self._rewrite()
            return
        self.rows.append(row)
        if new or not self.path.exists():
            self.columns += new
            self._rewrite()
            return
        try:
            with open(self.path, "a", newline="") as handle:
                size = handle.tell()
                try:
                    csv.DictWriter(handle, self.columns).writerow(row)
                    handle.flush()
                except OSError:
                    handle.truncate(size)  # a disk that filled mid-row: drop the partial row
                    raise
        except OSError as err:
            raise unwritable(self.path, err) from None

    def _rewrite(self) -> None:
        with atomic_open(self.path, "w") as handle:
            writer = csv.DictWriter(handle, self.columns)
            writer.writeheader()
            writer.writerows(self.rows)


class WandbRun:
    """A W&B run in the run folder; every call is guarded so W&B can never stop training."""

    def __init__(self, run: RunFolder, cfg: LoggerConfig, experiment: str, config: dict[str, Any]):
        self.run = None
        if cfg.wandb.mode == "disabled":
            return
        meta = run.meta()
        kwargs = dict(
            dir=str(run.path),
            project=cfg.wandb.project,
            entity=cfg.wandb.entity,
            group=cfg.wandb.group or experiment,
            tags=list(cfg.wandb.tags),
            name=run.path.name,
            config=config,
            id=meta.get("wandb_id"),  # kept in run.json: a resumed run continues the W&B run
            resume="allow",
        )
        for mode in dict.fromkeys([cfg.wandb.mode, "offline"]):  # online falls back to offline
            try:
                self.run = _wandb_init(mode, kwargs)
                break
            except Exception as err:  # noqa: BLE001 - any W&B failure must not stop training
                warnings.warn(f"W&B {mode} run could not start ({err})", stacklevel=2)
        if self.run is not None and meta.get("wandb_id") != self.run.id:
            run.update_meta(wandb_id=self.run.id)

    def log(self, metrics: dict[str, float], step: int) -> None:
        if self.run is not None:
            try:
                self.run.log(metrics, step=step)
            except Exception as err:  # noqa: BLE001
                self._fail(err)

    def log_video(self, key: str, path: str, step: int) -> None:
        if self.run is not None:
            try:
                import wandb

                self.run.log({key: wandb.Video(path, format="mp4")}, step=step)
            except Exception as err:  # noqa: BLE001
                self._fail(err)

    def finish(self, summary: dict[str, Any]) -> None:
        if self.run is not None:
            try:
                self.run.summary.update(summary)
                self.run.finish()
            except Exception as err:  # noqa: BLE001
                self._fail(err)

    def _fail(self, err: Exception) -> None:
        warnings.warn(f"W&B disabled for the rest of this run: {err}", stacklevel=3)
        self.run = None


WANDB_INIT_TIMEOUT = float(os.environ.get("RLPIPE_WANDB_INIT_TIMEOUT", "30"))
"""Seconds W&B may take to start a run before rlpipe goes on without it (or offline);
the environment variable RLPIPE_WANDB_INIT_TIMEOUT overrides it."""


def _wandb_init(mode: str, kwargs: dict[str, Any]):
    import wandb

    settings = wandb.Settings(
        silent=True, console="off", x_disable_stats=True, init_timeout=WANDB_INIT_TIMEOUT
    )
    return wandb.init(mode=mode, settings=settings, **kwargs)


class Tracker:
    """Everything a training loop reports goes through here."""

    def __init__(
        self,
        run: RunFolder,
        cfg: LoggerConfig,
        experiment: str,
        config: dict[str, Any],
        total_frames: int,
        start_frames: int = 0,
        resume_step: int | None = None,
    ):
        self.csv = MetricsCSV(run.metrics, resume_step)
        self.wandb = WandbRun(run, cfg, experiment, config)
        self.pending: dict[str, Any] = {}
        self.pending_step: int | None = None
        self.start = time.perf_counter()
        show = {"auto": sys.stderr.isatty(), "always": True, "never": False}[cfg.progress]
        self.bar = tqdm(
            total=total_frames,
            initial=start_frames,
            unit="frame",
            disable=not show,
            dynamic_ncols=True,
            smoothing=0.1,
        )
        self.last_eval: float | None = None

    def log(self, metrics: dict[str, float], step: int) -> None:
        """Record metrics at ``step``; calls with the same step make one CSV row."""
        if self.pending_step is not None and step != self.pending_step:
            self.flush()
        self.pending_step = step
        self.pending.update({k: _number(v) for k, v in metrics.items()})
        if "eval/mean_return" in metrics:
            self.last_eval = float(metrics["eval/mean_return"])

    def flush(self) -> None:
        if self.pending_step is None:
            return
        self.csv.append({"step": self.pending_step, **self.pending})
        self.wandb.log(self.pending, self.pending_step)
        self.pending, self.pending_step = {}, None

    def progress(self, frames: int) -> None:
        self.bar.n = frames
        if self.last_eval is not None:
            self.bar.set_postfix(eval_return=f"{self.last_eval:.1f}", refresh=False)
        self.bar.refresh()

    def close(self, summary: dict[str, Any]) -> None:
        self.flush()
        self.bar.close()
        self.wandb.finish(summary)


def _number(value: Any) -> float | int:
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int):
        return value
    value = float(value)
    return value if math.isfinite(value) else float("nan")
