"""Atomic file writes: a crash or a kill never leaves a half-written file behind.

Write to a temporary file in the same folder, fsync it, rename it over the target (atomic on
POSIX), then fsync the folder so the rename itself survives a power cut.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from rlpipe.config import RlpipeError

_UMASK = os.umask(0)
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike, mode: str = "w", newline: str | None = ""
) -> Iterator[IO[Any]]:
    """Open a temporary file that replaces ``path`` only if the block completes."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise unwritable(path, err) from None
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual permissions
        with os.fdopen(fd, mode, **({} if "b" in mode else {"newline": newline})) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(err, OSError):  # disk full, file size limit, folder gone: one clear line
            raise unwritable(path, err) from None
        raise
    fsync_dir(path.parent)


def unwritable(path: str | os.PathLike, err: OSError) -> RlpipeError:
    """The error of a failed write: the file, the system's reason, what is needed."""
    return RlpipeError(
        f"cannot write {path}: {err.strerror or err}; allowed: a writable folder with free "
        "space (the files written before are intact)"
    )


def fsync_dir(folder: str | os.PathLike) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def write_text(path: str | os.PathLike, text: str) -> None:
    with atomic_open(path, "w") as handle:
        handle.write(text)


def write_json(path: str | os.PathLike, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=True, default=_jsonable) + "\n")


def _jsonable(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON serializable: {type(value).__name__}")
