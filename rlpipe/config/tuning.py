"""`rlpipe tune`'s own settings (``tune.KEY=VALUE``, not a run's keys) and its search space.

A search space is a YAML mapping from a run's config key (dotted, as on the command line) to a
distribution, one of:

    algo.lr:         {low: 1.0e-4, high: 3.0e-3, log: true}   # float, log-uniform
    algo.tau:        {low: 0.001, high: 0.02}                  # float, uniform
    algo.n_step:     {low: 1, high: 5}                         # int (both bounds integers)
    algo.gamma:      {low: 0.95, high: 0.995, step: 0.005}     # float on a grid
    algo.batch_size: {choices: [64, 128, 256]}                 # categorical
    algo.hidden:     {choices: [[128, 128], [256, 256]]}       # lists are choices too

``type: float | int | categorical`` may say the kind explicitly (else it follows from the keys
and the bounds). Every key of the space is checked against the experiment's config (the low and
high bound, or each choice, composed as an override) before anything is written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .base import NO_VALUE, ConfigError, RlpipeError, Schema, ge, gt, one_of, opt

KINDS = ("float", "int", "categorical")
"""The distributions a search space may name (Optuna's float, int and categorical)."""
SPEC_KEYS = {"type", "low", "high", "log", "step", "choices"}


@dataclass
class TuneConfig(Schema):
    """How `rlpipe tune` searches (given as tune.KEY=VALUE; not a run's key)."""

    trials: int = opt(20, ge(1))
    """Trials to finish (completed, pruned or failed); a trial a kill cut off runs again on
    resume and counts once."""
    space: str | None = None
    """The search space, a YAML file (see rlpipe/config/tuning.py); null: the experiment's
    preset in configs/tune/<experiment>.yaml."""
    jobs: int = opt(1, ge(1))
    """Trials at once: worker processes on this machine (backend local) or Ray tasks (ray),
    all on the one study."""
    backend: str = opt("local", one_of("local", "ray"))
    """local: the trials in this process (jobs 1) or in jobs worker processes; ray: jobs Ray
    tasks, each running trials against the study's storage (needs rlpipe[distributed])."""
    ray_address: str | None = None
    """backend ray: the cluster to join; null: $RAY_ADDRESS, or a local Ray instance."""
    cpus_per_trial: float = opt(1.0, gt(0.0))
    """backend ray: CPUs Ray reserves for each worker."""
    pruner: str = opt("median", one_of("median", "halving", "none"))
    """Stop bad trials from their validation curves: Optuna's MedianPruner (below the median
    of the trials before at the same frame count), SuccessiveHalvingPruner, or none."""
    startup_trials: int = opt(3, ge(0))
    """Trials that finish before the median pruner prunes anything."""
    warmup_frames: int = opt(0, ge(0))
    """Frames a trial runs before the median pruner may prune it."""
    random_trials: int = opt(4, ge(1))
    """Trials TPE samples at random before it models the results (its n_startup_trials)."""
    storage: str | None = None
    """An Optuna storage URL (e.g. postgresql://user@host/db, for a cluster whose nodes share
    no filesystem); null: SQLite in the tune folder (study.db)."""


@dataclass(frozen=True)
class Param:
    """One dimension of a search space."""

    key: str
    """The run's config key it sets (an override: key=value)."""
    kind: str
    """float, int or categorical."""
    low: float | int | None = None
    high: float | int | None = None
    log: bool = False
    step: float | int | None = None
    choices: tuple[Any, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        if self.kind == "categorical":
            return {"type": self.kind, "choices": list(self.choices)}
        spec = {"type": self.kind, "low": self.low, "high": self.high, "log": self.log}
        return spec | ({"step": self.step} if self.step is not None else {})

    def samples(self) -> list[Any]:
        """Values that together reach every corner of the dimension (checked before a search)."""
        return list(self.choices) if self.kind == "categorical" else [self.low, self.high]


def load_space(path: str | Path, source: str = "tune.space") -> list[Param]:
    """Read and check a search-space file; one-line RlpipeError naming what is wrong."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError(
            source, str(path), "a readable YAML file", f"cannot be read ({err.strerror})"
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        first = str(err).splitlines()[0]
        raise ConfigError(source, str(path), "a YAML mapping", f"is not YAML ({first})") from None
    return parse_space(data, f"{source} ({path})")


def parse_space(data: Any, where: str = "tune.space") -> list[Param]:
    """The Params of a mapping ``{key: spec}`` (see the module's docstring)."""
    if not isinstance(data, dict) or not data:
        raise RlpipeError(
            f"{where} is not a non-empty mapping; allowed: KEY: {{low: A, high: B}} or KEY: "
            "{choices: [...]} per line"
        )
    return [parse_param(str(key), spec, where) for key, spec in data.items()]


def parse_param(key: str, spec: Any, where: str = "tune.space") -> Param:
    """One dimension: a mapping with low and high (and log, step) or choices."""
    name = f"{where} {key}"
    allowed = "{low: A, high: B[, log: true][, step: S]} or {choices: [a, b, ...]}"
    if not isinstance(spec, dict):
        raise ConfigError(name, spec, allowed, "is not a distribution")
    unknown = set(spec) - SPEC_KEYS
    kind = spec.get("type")
    if unknown or (kind is not None and kind not in KINDS):
        shown = ", ".join(sorted(map(str, unknown))) if unknown else f"type {kind}"
        raise ConfigError(
            name,
            spec,
            f"type {', '.join(KINDS)} ({allowed})",
            f"is not a distribution Optuna knows ({shown})",
        )
    if kind is None:
        kind = "categorical" if "choices" in spec else _numeric_kind(spec)
    if kind == "categorical":
        choices = spec.get("choices")
        if set(spec) - {"type", "choices"}:
            raise ConfigError(name, spec, "{choices: [...]} alone", "mixes choices and a range")
        if not isinstance(choices, list) or not choices:
            raise ConfigError(name, spec, "{choices: [a, b, ...]} (non-empty)", "is empty")
        return Param(key, kind, choices=tuple(_frozen(c) for c in choices))
    return _range(name, key, kind, spec, allowed)


def _numeric_kind(spec: dict) -> str:
    bounds = [spec.get("low"), spec.get("high"), spec.get("step")]
    ints = all(isinstance(b, int) and not isinstance(b, bool) for b in bounds if b is not None)
    return "int" if ints and spec.get("low") is not None else "float"


def _range(name: str, key: str, kind: str, spec: dict, allowed: str) -> Param:
    low, high, log, step = (
        spec.get("low"),
        spec.get("high"),
        spec.get("log", False),
        spec.get("step"),
    )
    number = (int,) if kind == "int" else (int, float)
    for bound, value in (("low", low), ("high", high)):
        if not isinstance(value, number) or isinstance(value, bool) or not math.isfinite(value):
            raise ConfigError(name, spec, f"{allowed} with a finite {kind} {bound}", "is missing")
    if not isinstance(log, bool):
        raise ConfigError(name, spec, "log: true or false", "has the wrong type")
    if low >= high:
        raise ConfigError(name, spec, "low < high", "is an empty or inverted range")
    if log and low <= 0:
        raise ConfigError(name, spec, "low > 0 with log: true", "is not allowed")
    if step is not None and (
        log or not isinstance(step, number) or isinstance(step, bool) or step <= 0
    ):
        raise ConfigError(name, spec, f"a {kind} step > 0, without log: true", "is not allowed")
    if kind == "float":
        low, high = float(low), float(high)
        step = None if step is None else float(step)
    return Param(key, kind, low=low, high=high, log=log, step=step)


def _frozen(choice: Any) -> Any:
    """Choices as hashable values (lists as tuples), as Optuna and override strings need."""
    return tuple(_frozen(c) for c in choice) if isinstance(choice, list) else choice


def override_value(value: Any) -> str:
    """A value as the right-hand side of a Hydra override (key=VALUE)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(override_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


PRESET_KEYS = ("experiment", "overrides", "about")
"""A preset file (a tune folder's best.yaml): ``experiment`` (a name in configs/experiment/),
``overrides`` (a list of key=value), ``about`` (what wrote it and why; read by no run)."""


def read_preset(path: str | Path) -> list[str]:
    """A preset file as overrides (``experiment=NAME`` first) for `rlpipe train preset=FILE`."""
    allowed = "a YAML file with experiment: NAME and overrides: [key=value, ...] (best.yaml)"
    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as err:
        raise ConfigError(
            "preset", str(path), allowed, f"cannot be read ({err.strerror})"
        ) from None
    except yaml.YAMLError:
        raise ConfigError("preset", str(path), allowed, "is not YAML") from None
    if not isinstance(data, dict) or not isinstance(data.get("experiment"), str):
        raise ConfigError("preset", str(path), allowed, "names no experiment")
    unknown = sorted(set(map(str, data)) - set(PRESET_KEYS))
    if unknown:
        raise ConfigError(
            f"preset {path}: {unknown[0]}", NO_VALUE, ", ".join(PRESET_KEYS), "is not a known key"
        )
    overrides = data.get("overrides") or []
    if not isinstance(overrides, list) or not all(
        isinstance(o, str) and "=" in o for o in overrides
    ):
        raise ConfigError(f"preset {path}: overrides", overrides, "a list of key=value strings")
    return [f"experiment={data['experiment']}", *overrides]
