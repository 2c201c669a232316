"""Policies shipped trained with rlpipe, as the RL Zoo ships its agents: ``policies/NAME/``
is a run folder (config.yaml, run.json, metrics.csv, summary.json, TRAINED.md with the command
that trained it) holding only its delivered checkpoint. `rlpipe eval|record|play|export|report
NAME` accept the name where a run folder is expected.

A name is resolved to a copy under ``runs/pretrained/NAME`` (made on first use, remade when the
shipped one's summary or checkpoint changes, e.g. converted to a new checkpoint format), so that
what those commands write (videos, exports, reports) never lands inside the installed package.
A path that exists always wins over a name.
"""

from __future__ import annotations

import filecmp
import shutil
from importlib import resources
from pathlib import Path

COPIES = Path("runs") / "pretrained"


def _root() -> Path:
    return Path(str(resources.files("rlpipe.policies")))


def names() -> list[str]:
    """The shipped policies' names."""
    root = _root()
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if (p / "config.yaml").is_file())


def hint() -> str:
    """What a "does not exist" line adds: the names that would have been accepted."""
    shipped = names()
    return f", or a shipped policy: {', '.join(shipped)}" if shipped else ""


def resolve(given: str, copies: Path = COPIES) -> str:
    """``given`` itself, unless it names no existing path and is a shipped policy's name: then
    the path of that policy's copy under ``copies``."""
    if Path(given).exists() or given not in names():
        return given
    source, target = _root() / given, copies / given
    if _same(source, target):
        return str(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{given}.copying")
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(source, tmp)
    if target.exists():  # an older shipped version: replaced whole
        shutil.rmtree(target)
    tmp.rename(target)
    print(f"{given}: the policy shipped with rlpipe, copied to {target}")
    return str(target)


def _same(source: Path, target: Path) -> bool:
    """Whether ``target`` holds ``source``'s summary.json and checkpoints as they are."""
    files = [Path("summary.json")]
    files += [p.relative_to(source) for p in (source / "checkpoints").iterdir()]
    return all(
        (target / f).is_file() and filecmp.cmp(source / f, target / f, shallow=False) for f in files
    )
