"""Option checks: one clear line naming the option, the value and what is allowed."""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any


def check_bool(name: str, value: Any) -> bool:
    """``value`` must be a bool (numpy bools included)."""
    if not isinstance(value, bool) and type(value).__name__ != "bool_":
        raise ValueError(f"{name}={value!r} is not allowed: expected True or False")
    return bool(value)


def check_int(name: str, value: Any, low: int) -> int:
    """``value`` must be an integer ``>= low``."""
    if isinstance(value, bool) or not isinstance(value, Integral) or value < low:
        raise ValueError(f"{name}={value!r} is not allowed: expected an integer >= {low}")
    return int(value)


def check_real(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    open_low: bool = False,
    open_high: bool = False,
) -> float:
    """``value`` must be a finite real number in ``[low, high]`` (ends open on request)."""
    left, right = ("(" if open_low else "["), (")" if open_high else "]")
    allowed = f"a number in {left}{low}, {high}{right}"
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{name}={value!r} is not allowed: expected {allowed}")
    below = value <= low if open_low else value < low
    above = value >= high if open_high else value > high
    if below or above:
        raise ValueError(f"{name}={value!r} is not allowed: expected {allowed}")
    return float(value)


def check_optional_positive(name: str, value: Any) -> float | None:
    """``value`` must be ``None`` (unlimited) or a finite number > 0."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{name}={value!r} is not allowed: expected None or a number > 0")
    if value <= 0:
        raise ValueError(f"{name}={value!r} is not allowed: expected None or a number > 0")
    return float(value)


def check_known(task: str, given: dict[str, Any], known: tuple[str, ...]) -> None:
    """Every key of ``given`` must be one of the task's options."""
    unknown = sorted(set(given) - set(known))
    if unknown:
        raise ValueError(
            f"unknown option {unknown[0]!r} for task {task!r}: allowed are {', '.join(known)}"
        )


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """``value`` must be one of the strings ``choices``."""
    if not isinstance(value, str) or value not in choices:
        allowed = ", ".join(repr(choice) for choice in choices)
        raise ValueError(f"{name}={value!r} is not allowed: expected one of {allowed}")
    return value


def check_interval(name: str, value: Any, low: float, high: float) -> tuple[float, float]:
    """``value`` must be a pair [a, b] of finite numbers with ``low <= a <= b <= high``."""
    allowed = f"a pair [a, b] with {low} <= a <= b <= {high}"
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise ValueError(f"{name}={value!r} is not allowed: expected {allowed}")
    a, b = value
    for end in (a, b):
        if isinstance(end, bool) or not isinstance(end, Real) or not math.isfinite(end):
            raise ValueError(f"{name}={value!r} is not allowed: expected {allowed}")
    if not low <= a <= b <= high:
        raise ValueError(f"{name}={value!r} is not allowed: expected {allowed}")
    return float(a), float(b)
