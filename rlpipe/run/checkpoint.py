"""Checkpoints: one file per save in <run_dir>/checkpoints/, written atomically.

A checkpoint is a dict saved with torch.save:

    format          CHECKPOINT_FORMAT (bumped when the layout changes)
    experiment      the experiment that wrote it (a resume from another one is refused)
    frames          environment frames collected when it was taken
    time_s          training wall-clock seconds so far
    rng             Python, NumPy and torch generator states
    state           the algorithm's own state (networks, optimizer, epsilon, replay buffer, ...)
"""

from __future__ import annotations

import contextlib
import pickle
import random
import re
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import torch

from rlpipe.config import RlpipeError

from .fileio import atomic_open

CHECKPOINT_FORMAT = 1
_NAME = re.compile(r"step_(\d+)\.pt$")


def rng_state() -> dict[str, Any]:
    return {
        "python": random.getstate(),
        "numpy": np.random.get_state(),  # noqa: NPY002 - libraries draw from it
        "torch": torch.get_rng_state(),
    }


def set_rng_state(state: dict[str, Any]) -> None:
    random.setstate(state["python"])
    np.random.set_state(state["numpy"])  # noqa: NPY002
    torch.set_rng_state(state["torch"])


def save(
    folder: Path, experiment: str, frames: int, time_s: float, state: dict[str, Any], keep: int
) -> Path:
    """Write checkpoints/step_<frames>.pt atomically and keep the newest ``keep`` files."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"step_{frames:012d}.pt"
    payload = {
        "format": CHECKPOINT_FORMAT,
        "experiment": experiment,
        "frames": frames,
        "time_s": time_s,
        "rng": rng_state(),
        "state": state,
    }
    with atomic_open(path, "wb") as handle:
        writer = _Writer(handle)
        try:
            torch.save(payload, writer)
        except RuntimeError:
            if writer.error is None:
                raise
            raise writer.error from None  # atomic_open turns it into one clear line
    for old in list_checkpoints(folder)[:-keep]:
        old.unlink(missing_ok=True)
    return path


class _Writer:
    """A file for torch.save that keeps the OSError of a failed write (disk full, file size
    limit), which torch's zip writer reports only as an opaque RuntimeError."""

    def __init__(self, handle):
        self.handle, self.error = handle, None

    def write(self, data) -> int:
        try:
            return self.handle.write(data)
        except OSError as err:
            self.error = err
            raise

    def flush(self) -> None:
        self.handle.flush()


def remove_partial_writes(folder: Path) -> list[Path]:
    """Delete the temporary files of writes a kill interrupted (never a complete checkpoint)."""
    stale = [p for p in folder.glob(".step_*.pt.*.tmp")] if folder.is_dir() else []
    for path in stale:
        path.unlink(missing_ok=True)
    return stale


@contextlib.contextmanager
def restoring(path: Path | None) -> Iterator[None]:
    """Around loading a checkpoint's state into the run's networks: a checkpoint whose shapes
    or entries do not fit (another env, other network sizes) ends with one clear line."""
    try:
        yield
    except (RuntimeError, KeyError, ValueError, IndexError) as err:
        first = str(err).strip().splitlines()
        detail = next((line.strip() for line in first[1:] if line.strip()), "") or (
            first[0] if first else type(err).__name__
        )
        raise RlpipeError(
            f"checkpoint {str(path)!r} does not fit this run ({detail}); allowed: a checkpoint "
            "of the same env and network sizes (resume without changing env.* or algo.hidden)"
        ) from None


def list_checkpoints(folder: Path) -> list[Path]:
    """Checkpoint files, oldest first (temporary files of an interrupted write are ignored)."""
    if not folder.is_dir():
        return []
    found = [p for p in folder.iterdir() if _NAME.match(p.name)]
    return sorted(found, key=lambda p: int(_NAME.match(p.name).group(1)))


def latest(folder: Path) -> Path | None:
    found = list_checkpoints(folder)
    return found[-1] if found else None


def load(path: Path, experiment: str | None = None) -> dict[str, Any]:
    """Load a checkpoint; a clear error if it is truncated, foreign or from another experiment."""
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except (RuntimeError, EOFError, pickle.UnpicklingError, zipfile.BadZipFile, OSError) as err:
        reason = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise RlpipeError(
            f"checkpoint {str(path)!r} is unreadable ({reason}); allowed: a "
            "complete checkpoint written by rlpipe"
        ) from None
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise RlpipeError(
            f"checkpoint {str(path)!r} is not an rlpipe checkpoint of format {CHECKPOINT_FORMAT}"
        )
    if experiment is not None and payload["experiment"] != experiment:
        raise RlpipeError(
            f"checkpoint {str(path)!r} belongs to experiment "
            f"{payload['experiment']!r}; allowed: one of experiment {experiment!r}"
        )
    return payload
