"""Checkpoints: one file per save in <run_dir>/checkpoints/, written atomically.

Three kinds, by file name:

    step_<frames>.pt        the rotation (the newest checkpoint.keep)
    best_<frames>.pt        the one with the best validation score so far (one file)
    confirmed_<frames>.pt   the policy whose goal was confirmed on held-out episodes (one file)

The *delivered* policy, what the final evaluation, `rlpipe eval`, the report and the videos use,
is the confirmed one, else the best, else the newest (``delivered``). TorchRL's
``CheckpointRotation`` keeps a best checkpoint too, but in its own directory-and-manifest format;
rlpipe's checkpoints stay single torch.save files written atomically (the fault tests rely on
it), and this rotation keeps the best beside the newest in the same way.

A checkpoint is a dict saved with torch.save, the same in every kind:

    format          CHECKPOINT_FORMAT (bumped when the layout changes; another one is refused)
    experiment      the experiment that wrote it (a resume from another one is refused)
    kind            "step", "best" or "confirmed"
    frames          environment frames collected when it was taken
    time_s          training wall-clock seconds so far
    rng             Python, NumPy and torch generator states
    score           best and confirmed: the validation (or confirmation) figures behind it
    run             the run state (run.progress.RunState.state_dict(): counters, recent
                    returns, goal, first crossing, confirmations, best score)
    modules         {name: state_dict()} of every module the algorithm named with
                    Session.checkpointed (actor, loss, optimizer, schedule, exploration,
                    replay buffer, the training worlds' generators, ...)

A resume continues from the newest checkpoint of any kind (``newest``): the run state is loaded
by the Session, the modules by ``load_modules``, each under its own name. Format 2 (before the
run state: one "state" dict of each family's own keys) converts with
scripts/upgrade_checkpoint.py.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import pickle
import random
import re
import time
import zipfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch

from rlpipe.config import RlpipeError

from .fileio import atomic_open

CHECKPOINT_FORMAT = 3
KINDS = ("step", "best", "confirmed")
_NAMES = {kind: re.compile(rf"{kind}_(\d+)\.pt$") for kind in KINDS}
_NAME = _NAMES["step"]
HOLD_WRITE = "RLPIPE_HOLD_CHECKPOINT_WRITE"
"""A test hook (tests/test_faults.py, tests/test_tune.py). Set to ``N`` or ``N:PART``, the N-th
checkpoint write of the process (of those whose ``/RUN/FILE``, the run folder's name and the
file's, contains PART) stops after its first bytes, creates ``.write-held`` beside the file and
waits to be killed, so that a test's SIGKILL lands during a write, never after it. Unset, as
everywhere outside those tests, it costs one lookup per save."""
HELD_MARK = ".write-held"
_writes = itertools.count(1)


class Stateful(Protocol):
    """What a checkpoint holds of a module: torch's state_dict protocol."""

    def state_dict(self) -> Any: ...

    def load_state_dict(self, state: Any) -> Any: ...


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
    folder: Path,
    experiment: str,
    frames: int,
    time_s: float,
    run: dict[str, Any],
    modules: Mapping[str, Stateful],
    keep: int,
    kind: str = "step",
    score: dict[str, Any] | None = None,
) -> Path:
    """Write checkpoints/<kind>_<frames>.pt atomically (``run``: the run state's state_dict;
    each of ``modules`` under its name); keep the newest ``keep`` step files, and one file of
    each other kind (the new one)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{kind}_{frames:012d}.pt"
    payload = {
        "format": CHECKPOINT_FORMAT,
        "experiment": experiment,
        "kind": kind,
        "frames": frames,
        "time_s": time_s,
        "rng": rng_state(),
        "score": score,
        "run": run,
        "modules": {name: module.state_dict() for name, module in modules.items()},
    }
    held = _held(path)
    with atomic_open(path, "wb") as handle:
        writer = _Writer(handle, held)
        try:
            torch.save(payload, writer)
        except RuntimeError:
            if writer.error is None:
                raise
            raise writer.error from None  # atomic_open turns it into one clear line
    kept = list_checkpoints(folder, kind)
    for old in kept[:-keep] if kind == "step" else [p for p in kept if p != path]:
        old.unlink(missing_ok=True)
    return path


def _held(path: Path) -> Path | None:
    """HOLD_WRITE's mark for this write, if it is the one to hold."""
    hold = os.environ.get(HOLD_WRITE)
    if not hold:
        return None
    count, _, part = hold.partition(":")
    if part not in f"/{path.parent.parent.name}/{path.name}" or next(_writes) != int(count):
        return None
    return path.parent / HELD_MARK


class _Writer:
    """A file for torch.save that keeps the OSError of a failed write (disk full, file size
    limit), which torch's zip writer reports only as an opaque RuntimeError."""

    def __init__(self, handle, held: Path | None = None):
        self.handle, self.error, self.held = handle, None, held

    def write(self, data) -> int:
        try:
            written = self.handle.write(data)
        except OSError as err:
            self.error = err
            raise
        if self.held is not None:  # HOLD_WRITE: the first bytes are on disk, the rest never
            self.handle.flush()
            self.held.touch()
            while True:
                time.sleep(60)
        return written

    def flush(self) -> None:
        self.handle.flush()


def remove_partial_writes(folder: Path) -> list[Path]:
    """Delete the temporary files of writes a kill interrupted (never a complete checkpoint)."""
    stale = [p for k in KINDS for p in folder.glob(f".{k}_*.pt.*.tmp")] if folder.is_dir() else []
    for path in stale:
        path.unlink(missing_ok=True)
    return stale


def load_modules(
    modules: Mapping[str, Stateful],
    saved: Mapping[str, Any],
    path: Path | None,
    optional: tuple[str, ...] = (),
) -> None:
    """Each of ``modules`` loads its state from a checkpoint's ``saved`` modules, by name; one
    the checkpoint lacks keeps its fresh state only where ``optional`` names it (a replay buffer
    saved only with checkpoint.replay_buffer). Anything that does not fit: one line."""
    with restoring(path):
        for name, module in modules.items():
            if name in saved:
                module.load_state_dict(saved[name])
            elif name not in optional:
                raise ValueError(f"it holds no {name!r}; it holds {', '.join(sorted(saved))}")


@contextlib.contextmanager
def restoring(path: Path | None) -> Iterator[None]:
    """Around loading a checkpoint into the run (its state, its modules, its generators): a
    checkpoint whose shapes or entries do not fit (another env, other network sizes) ends with
    one clear line."""
    try:
        yield
    except (RuntimeError, KeyError, ValueError, IndexError, TypeError, AttributeError) as err:
        first = str(err).strip().splitlines()
        detail = next((line.strip() for line in first[1:] if line.strip()), "") or (
            first[0] if first else type(err).__name__
        )
        raise RlpipeError(
            f"checkpoint {str(path)!r} does not fit this run ({detail}); allowed: a checkpoint "
            "of the same env and network sizes (resume without changing env.* or algo.hidden)"
        ) from None


def list_checkpoints(folder: Path, kind: str = "step") -> list[Path]:
    """Checkpoint files of ``kind``, oldest first (temporary files of an interrupted write are
    ignored)."""
    if not folder.is_dir():
        return []
    name = _NAMES[kind]
    found = [p for p in folder.iterdir() if name.match(p.name)]
    return sorted(found, key=lambda p: int(name.match(p.name).group(1)))


def latest(folder: Path, kind: str = "step") -> Path | None:
    """The newest checkpoint of ``kind`` (step: what a resume continues from)."""
    found = list_checkpoints(folder, kind)
    return found[-1] if found else None


def newest(folder: Path) -> Path | None:
    """The newest checkpoint of any kind, by frames (a step one where two share them): what a
    resume continues from. A run killed after its first best checkpoint, before any step one,
    resumes from the best; every kind holds the whole state."""
    found = [
        (int(p.stem.split("_")[1]), k == "step", p)
        for k in KINDS
        for p in list_checkpoints(folder, k)
    ]
    return max(found)[2] if found else None


def delivered(folder: Path) -> Path | None:
    """The delivered policy's checkpoint: the confirmed one, else the best, else the newest."""
    return latest(folder, "confirmed") or latest(folder, "best") or latest(folder)


_LAYOUT = {
    "experiment": str,
    "kind": str,
    "frames": int,
    "time_s": float,
    "rng": dict,
    "run": dict,
    "modules": dict,
}
"""The type of each entry of a checkpoint (``load`` checks them)."""

CHOICES = ("delivered", "latest", "best", "confirmed")
"""What `checkpoint=...` may name besides a frame count."""


def chosen(folder: Path, choice: str = "delivered") -> Path | None:
    """The checkpoint ``choice`` names: delivered, latest, best, confirmed, or the step file
    of that many frames."""
    if choice == "delivered":
        return delivered(folder)
    if choice in ("latest", "best", "confirmed"):
        return latest(folder, "step" if choice == "latest" else choice)
    if choice.isdigit():
        return next(
            (
                path
                for kind in KINDS
                for path in list_checkpoints(folder, kind)
                if int(_NAMES[kind].match(path.name).group(1)) == int(choice)
            ),
            None,
        )
    raise RlpipeError(
        f"checkpoint={choice!r} is not allowed; allowed: {', '.join(CHOICES)} or a frame count"
    )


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
    if not isinstance(payload, dict) or "format" not in payload:
        raise RlpipeError(
            f"checkpoint {str(path)!r} is not an rlpipe checkpoint (no format); allowed: a "
            f"checkpoint written by rlpipe (format {CHECKPOINT_FORMAT})"
        )
    if payload["format"] != CHECKPOINT_FORMAT:
        raise RlpipeError(
            f"checkpoint {str(path)!r} is of format {payload['format']!r}; allowed: format "
            f"{CHECKPOINT_FORMAT} (scripts/upgrade_checkpoint.py converts format 2)"
        )
    wrong = next((k for k, kind in _LAYOUT.items() if not isinstance(payload.get(k), kind)), None)
    if wrong is not None:
        raise RlpipeError(
            f"checkpoint {str(path)!r} is corrupt (its {wrong!r} is missing or not a "
            f"{_LAYOUT[wrong].__name__}); allowed: a complete checkpoint written by rlpipe"
        )
    if experiment is not None and payload["experiment"] != experiment:
        raise RlpipeError(
            f"checkpoint {str(path)!r} belongs to experiment "
            f"{payload['experiment']!r}; allowed: one of experiment {experiment!r}"
        )
    return payload
