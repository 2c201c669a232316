"""The run folder: the contract that `rlpipe eval`, `rlpipe report` and users rely on.

<run_dir>/config.yaml     resolved config
<run_dir>/run.json        how it was made: experiment, group choices, overrides, W&B run id
<run_dir>/metrics.csv     one row per logging step: `step` plus metric names
<run_dir>/summary.json    final figures, flat keys (eval/mean_return, time/total_s, ...)
<run_dir>/checkpoints/    step_<frames>.pt, written atomically
<run_dir>/videos/         evaluation episodes as mp4, where the env renders
<run_dir>/wandb/          the W&B run files (offline by default)
"""

from __future__ import annotations

import contextlib
import datetime as dt
import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rlpipe import __version__
from rlpipe.config import Composed, RlpipeError

from .fileio import write_json, write_text

RUNS_ROOT = Path("runs")


class RunFolder:
    """Paths of one run folder and atomic writers for its files."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    config = property(lambda self: self.path / "config.yaml")
    meta_path = property(lambda self: self.path / "run.json")
    metrics = property(lambda self: self.path / "metrics.csv")
    summary_path = property(lambda self: self.path / "summary.json")
    checkpoints = property(lambda self: self.path / "checkpoints")
    videos = property(lambda self: self.path / "videos")

    @classmethod
    def create(cls, composed: Composed) -> RunFolder:
        """Make a new run folder for a checked config; refuse one that already holds a run."""
        if composed.cfg.run_dir:
            path = Path(composed.cfg.run_dir)
        else:
            stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
            path = _unique(RUNS_ROOT / f"{composed.experiment}-{stamp}")
        if path.exists() and not path.is_dir():
            raise RlpipeError(
                f"run_dir={str(path)!r} is a file, not a folder; allowed: a new or empty folder"
            )
        if path.exists() and any(path.iterdir()):
            raise RlpipeError(
                f"run_dir={str(path)!r} already holds files; allowed: a new or empty folder "
                f"(or resume={str(path)!r} to continue it)"
            )
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise RlpipeError(f"run_dir={str(path)!r} cannot be created: {err.strerror}") from None
        run = cls(path)
        write_text(run.config, composed_yaml(composed))
        write_json(
            run.meta_path,
            {
                "experiment": composed.experiment,
                "choices": composed.choices,
                "overrides": composed.overrides,
                "created": dt.datetime.now().isoformat(timespec="seconds"),
                "rlpipe_version": __version__,
            },
        )
        return run

    @classmethod
    def open(cls, path: str | Path) -> RunFolder:
        """An existing run folder; a clear error if it is missing or is not one."""
        run = cls(path)
        if not run.path.is_dir():
            from .shipped import hint

            raise RlpipeError(
                f"run folder {str(path)!r} does not exist; allowed: a folder "
                f"written by `rlpipe train`{hint()}"
            )
        for needed in (run.config, run.meta_path):
            if not needed.is_file():
                raise RlpipeError(
                    f"run folder {str(path)!r} has no {needed.name}; allowed: a "
                    "folder written by `rlpipe train`"
                )
        run.meta()
        run.read_config()
        return run

    def read_config(self) -> dict[str, Any]:
        """config.yaml, checked: a mapping of the config's sections. (A resumed or evaluated
        run recomposes its config from run.json; a damaged config.yaml still stops it, with one
        line, rather than being ignored.)"""
        import yaml

        try:
            data = yaml.safe_load(self.config.read_text())
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
            why = getattr(err, "problem", None) or type(err).__name__
            data, problem = None, f"not valid YAML ({why})"
        else:
            problem = "not a mapping of the config's sections"
        if not isinstance(data, dict) or not {"env", "algo", "eval"} <= set(data):
            raise RlpipeError(
                f"run folder {str(self.path)!r}: config.yaml is corrupt ({problem}); allowed: "
                "the config.yaml `rlpipe train` writes"
            )
        return data

    def meta(self) -> dict[str, Any]:
        """run.json, checked: its experiment a name, its overrides a list of key=value."""
        meta = read_json_object(self.meta_path)
        overrides = meta.get("overrides")
        if not isinstance(meta.get("experiment"), str):
            wrong = f"its experiment is {meta.get('experiment')!r}, not a name"
        elif not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
            wrong = f"its overrides are {overrides!r}, not a list of key=value"
        else:
            return meta
        raise RlpipeError(
            f"run folder {str(self.path)!r}: run.json is corrupt ({wrong}); allowed: the "
            "run.json `rlpipe train` writes"
        )

    def update_meta(self, **fields: Any) -> None:
        write_json(self.meta_path, {**self.meta(), **fields})

    def write_summary(self, summary: dict[str, Any]) -> None:
        write_json(self.summary_path, summary)

    def read_summary(self) -> dict[str, Any]:
        """summary.json ({} before the run has finished), checked: its figures are numbers."""
        if not self.summary_path.exists():
            return {}
        summary = read_json_object(self.summary_path)
        for key, value in summary.items():
            if key.split("/")[0] in FIGURES and not isinstance(value, (int, float)):
                raise RlpipeError(
                    f"run folder {str(self.path)!r}: summary.json is corrupt ({key} is "
                    f"{value!r}, not a number); allowed: the summary.json `rlpipe train` writes"
                )
        return summary

    @contextlib.contextmanager
    def discard_on_error(self, unless_started: bool = False) -> Iterator[None]:
        """Remove the folder if the block fails: bad input leaves nothing behind. With
        ``unless_started``, a run that has already logged metrics or saved a checkpoint is
        kept (it can be resumed)."""
        try:
            yield
        except BaseException:
            started = self.metrics.exists() or (
                self.checkpoints.is_dir() and any(self.checkpoints.iterdir())
            )
            if not (unless_started and started):
                shutil.rmtree(self.path, ignore_errors=True)
            raise


FIGURES = ("eval", "final", "train", "time", "goal", "confirm", "first_crossing", "solved")
"""summary.json's sections whose values are all numbers."""


def read_json_object(path: Path) -> dict[str, Any]:
    """A JSON object file of a run folder, checked: a corrupt one ends with one line naming it."""
    name = path.name
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        why = "not valid JSON" if isinstance(err, ValueError) else err.strerror or str(err)
        raise RlpipeError(
            f"run folder {str(path.parent)!r}: {name} is corrupt ({why}); allowed: the "
            f"{name} `rlpipe train` writes"
        ) from None
    if not isinstance(data, dict):
        raise RlpipeError(
            f"run folder {str(path.parent)!r}: {name} is corrupt (a JSON "
            f"{type(data).__name__}, not an object); allowed: the {name} `rlpipe train` writes"
        )
    return data


def composed_yaml(composed: Composed) -> str:
    from omegaconf import OmegaConf

    header = f"# rlpipe {__version__}, experiment {composed.experiment}\n"
    return header + OmegaConf.to_yaml(composed.resolved)


def _unique(path: Path) -> Path:
    candidate, n = path, 1
    while candidate.exists():
        n += 1
        candidate = path.with_name(f"{path.name}-{n}")
    return candidate
