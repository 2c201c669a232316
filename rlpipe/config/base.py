"""The base of every config schema: declarative range checks and a record of which keys are read.

Each schema is a dataclass whose fields carry a check in their metadata (``field(metadata=...)``)
and a docstring under the field. ``validate`` walks a config tree and raises ``ConfigError`` naming
the full key, the value and what is allowed. ``Schema.__getattribute__`` records every field read
while tracking is on, so a test can prove that no key of any experiment is read by nothing.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable, Iterator
from typing import Any


class RlpipeError(Exception):
    """An error the user can act on: the CLI prints its message as one line and exits with 2."""


NO_VALUE = object()
"""ConfigError's value when there is none to show (an unknown key set in a YAML file)."""


class ConfigError(RlpipeError):
    """A config value that is missing, of the wrong type or out of range."""

    def __init__(self, key: str, value: Any, allowed: str, problem: str = "is not allowed"):
        self.key, self.value, self.allowed = key, value, allowed
        shown = key if value is NO_VALUE else f"{key}={value!r}"
        super().__init__(f"{shown} {problem}; allowed: {allowed}")


@dataclasses.dataclass(frozen=True)
class Check:
    """A predicate on a field value and the words that tell the user what is allowed."""

    test: Callable[[Any], bool]
    allowed: str
    choices: tuple = ()
    """one_of's values (tests check the name lists against the registries)."""


def gt(low: float) -> Check:
    return Check(lambda v: v > low, f"a number > {low}")


def ge(low: float) -> Check:
    return Check(lambda v: v >= low, f"a number >= {low}")


def between(low: float, high: float, low_open: bool = False, high_open: bool = False) -> Check:
    left, right = ("(" if low_open else "["), (")" if high_open else "]")

    def test(v: float) -> bool:
        above = v > low if low_open else v >= low
        below = v < high if high_open else v <= high
        return above and below

    return Check(test, f"a number in {left}{low}, {high}{right}")


def one_of(*choices: Any) -> Check:
    return Check(lambda v: v in choices, "one of " + ", ".join(map(str, choices)), choices)


def each(check: Check | None = None, kind: type = int, nonempty: bool = False) -> Check:
    """A flat list of ``kind`` values (no nested lists, no booleans for numbers), each passing
    ``check``; ``nonempty``: at least one."""

    def test(values: Any) -> bool:
        if not isinstance(values, (list, tuple)) or (nonempty and not values):
            return False
        return all(
            isinstance(v, kind) and not isinstance(v, bool) and (check is None or check.test(v))
            for v in values
        )

    name = {int: "integers", str: "strings", float: "numbers"}.get(kind, kind.__name__)
    what = f"{name} ({check.allowed.removeprefix('a number ')})" if check else name
    return Check(test, f"a {'non-empty ' if nonempty else ''}list of {what}")


def optional(check: Check) -> Check:
    return Check(lambda v: v is None or check.test(v), f"null or {check.allowed}")


def opt(default: Any = dataclasses.MISSING, check: Check | None = None, factory: Any = None):
    """A dataclass field with an optional range check (the docstring goes under the field)."""
    metadata = {"check": check} if check else {}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


_TRACK: dict[str, Any] = {"on": False, "reads": set()}


class Schema:
    """Mixin for config dataclasses: records reads of its fields while tracking is on."""

    def __getattribute__(self, name: str) -> Any:
        if _TRACK["on"] and not name.startswith("_"):
            fields = object.__getattribute__(self, "__dataclass_fields__")
            if name in fields:
                _TRACK["reads"].add((type(self).__name__, name))
        return object.__getattribute__(self, name)


@contextlib.contextmanager
def tracking_reads() -> Iterator[set[tuple[str, str]]]:
    """Record (schema name, field) for every config field read inside the block, in a set of
    the block's own (an enclosing block's set gets them too)."""
    previous, outer = _TRACK["on"], _TRACK["reads"]
    reads: set[tuple[str, str]] = set()
    _TRACK["on"], _TRACK["reads"] = True, reads
    try:
        yield reads
    finally:
        _TRACK["on"], _TRACK["reads"] = previous, outer
        outer |= reads


@contextlib.contextmanager
def untracked() -> Iterator[None]:
    previous = _TRACK["on"]
    _TRACK["on"] = False
    try:
        yield
    finally:
        _TRACK["on"] = previous


def validate(node: Any, prefix: str = "") -> None:
    """Run every field's check in a tree of schema dataclasses; raise ConfigError on the first."""
    with untracked():
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            key = f"{prefix}{f.name}"
            check: Check | None = f.metadata.get("check")
            if check is not None and not check.test(value):
                raise ConfigError(key, value, check.allowed, "is out of range")
            if dataclasses.is_dataclass(value):
                validate(value, key + ".")
        extra = getattr(node, "_cross_checks", None)
        if extra is not None:
            extra(prefix)
