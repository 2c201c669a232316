"""Sweeps (`rlpipe train -m seed=0,1,2 algo.lr=1e-3,3e-4`): Hydra's own sweep grammar and its
basic sweeper's cartesian product, one normal run folder per job, all in one W&B group.

Every job's config is checked before the first one starts, so a bad value in any job fails the
whole sweep at once with nothing written. The sweep folder holds ``sweep.json`` (the jobs and
their overrides) and the jobs' run folders ``0/``, ``1/``, ...

``sweep.KEY=VALUE`` overrides say how the jobs run (config.SweepConfig): one after the other
here (``sweep.backend=local``), or each job a Ray task (``sweep.backend=ray``: as many at once
as the cluster has CPUs for, ``sweep.cpus_per_job`` each), every job a normal run folder.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from rlpipe.config import (
    Composed,
    ConfigError,
    RlpipeError,
    SweepConfig,
    compose_run,
    untracked,
    validate,
)
from rlpipe.run.fileio import write_json
from rlpipe.run.folder import RUNS_ROOT
from rlpipe.run.session import EXIT_CODES

from .collectors import require_ray
from .ray_sweep import run_jobs


def expand(overrides: list[str]) -> list[list[str]]:
    """The jobs of a sweep: one override list per combination of the swept values."""
    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
        (jobs,) = BasicSweeper.split_arguments(parsed, max_batch_size=None)
    except HydraException as err:
        raise RlpipeError(f"{str(err).splitlines()[0]}; allowed: key=a,b,c sweeps") from None
    return jobs


def sweep_options(overrides: list[str]) -> tuple[SweepConfig, list[str]]:
    """The ``sweep.KEY=VALUE`` overrides as a checked SweepConfig, and the jobs' overrides."""
    return group_options(overrides, SweepConfig, "sweep")


def group_options(
    overrides: list[str], schema: type, prefix: str, base: dict | None = None
) -> tuple[Any, list[str]]:
    """The ``PREFIX.KEY=VALUE`` overrides as a checked ``schema`` object (on top of ``base``,
    a dict of its fields), and the other overrides."""
    given = [o for o in overrides if o.startswith(f"{prefix}.")]
    fields = [f.name for f in dataclasses.fields(schema)]
    for item in given:
        key, _, value = item.partition("=")
        if key.removeprefix(f"{prefix}.") not in fields:
            raise ConfigError(
                key,
                value,
                f"the keys of {prefix} ({schema.__name__}): " + ", ".join(fields),
                "is unknown",
            )
    try:
        node = OmegaConf.merge(
            OmegaConf.structured(schema),
            base or {},
            OmegaConf.from_dotlist([o.removeprefix(f"{prefix}.") for o in given]),
        )
        options = OmegaConf.to_object(node)
    except OmegaConfBaseException as err:
        name = str(getattr(err, "full_key", "?"))
        with untracked():
            kind = {f.name: f.type for f in dataclasses.fields(schema)}.get(name, "?")
        value = getattr(err, "value", "?")
        raise ConfigError(
            f"{prefix}.{name}", value, f"a value of type {kind}", "has the wrong type"
        ) from None
    with untracked():
        validate(options, f"{prefix}.")
    return options, [o for o in overrides if not o.startswith(f"{prefix}.")]


def run_sweep(overrides: list[str], train: Callable[[Composed], int]) -> int:
    """Run every job of the sweep with ``train`` (a checked config -> its exit code; the command
    line passes rlpipe.algos.registry.train_run); returns the worst exit code."""
    options, overrides = sweep_options(overrides)
    if options.backend == "ray":
        require_ray("sweep.backend")
    fixed = [o for o in overrides if not o.startswith(("run_dir=", "logger.wandb.group="))]
    jobs = expand(fixed)
    composed = [compose_run(job) for job in jobs]  # all checked before anything runs
    name = composed[0].experiment
    given = [o.split("=", 1)[1] for o in overrides if o.startswith("run_dir=")]
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    root = Path(given[-1]) if given else RUNS_ROOT / f"{name}-sweep-{stamp}"
    root = root.resolve()  # a Ray job runs in another folder, perhaps on another machine
    if root.exists() and any(root.iterdir()):
        raise RlpipeError(
            f"run_dir={str(root)!r} already holds files; allowed: a new or "
            "empty folder for the sweep"
        )
    groups = [o.split("=", 1)[1] for o in overrides if o.startswith("logger.wandb.group=")]
    group = groups[-1] if groups else root.name
    root.mkdir(parents=True, exist_ok=True)
    write_json(
        root / "sweep.json",
        {
            "experiment": name,
            "group": group,
            "sweep": dataclasses.asdict(options),
            "jobs": [
                {"run_dir": str(root / str(i)), "overrides": job} for i, job in enumerate(jobs)
            ],
        },
    )
    runs = [
        [*job, f"run_dir={root / str(i)}", f"logger.wandb.group={group}"]
        for i, job in enumerate(jobs)
    ]
    if options.backend == "ray":
        return max(run_jobs(runs, options, [" ".join(job) for job in jobs], train))
    codes = []
    for i, run in enumerate(runs):
        print(f"[sweep {i + 1}/{len(jobs)}] {' '.join(jobs[i])}", flush=True)
        codes.append(train(compose_run(run)))
        if codes[-1] in EXIT_CODES.values():  # interrupted: stop the sweep too
            break
    return max(codes)
