"""Sweeps (`rlpipe train -m seed=0,1,2 algo.lr=1e-3,3e-4`): Hydra's own sweep grammar and its
basic sweeper's cartesian product, one normal run folder per job, all in one W&B group.

Every job's config is checked before the first one starts, so a bad value in any job fails the
whole sweep at once with nothing written. The sweep folder holds ``sweep.json`` (the jobs and
their overrides) and the jobs' run folders ``0/``, ``1/``, ...
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException

from rlpipe.config import RlpipeError, compose_run
from rlpipe.fileio import write_json
from rlpipe.runs import RUNS_ROOT


def expand(overrides: list[str]) -> list[list[str]]:
    """The jobs of a sweep: one override list per combination of the swept values."""
    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
        (jobs,) = BasicSweeper.split_arguments(parsed, max_batch_size=None)
    except HydraException as err:
        raise RlpipeError(f"{str(err).splitlines()[0]}; allowed: key=a,b,c sweeps") from None
    return jobs


def run_sweep(overrides: list[str]) -> int:
    from rlpipe import session

    fixed = [o for o in overrides if not o.startswith(("run_dir=", "logger.wandb.group="))]
    jobs = expand(fixed)
    composed = [compose_run(job) for job in jobs]  # all checked before anything runs
    name = composed[0].experiment
    given = [o.split("=", 1)[1] for o in overrides if o.startswith("run_dir=")]
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    root = Path(given[-1]) if given else RUNS_ROOT / f"{name}-sweep-{stamp}"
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
            "jobs": [
                {"run_dir": str(root / str(i)), "overrides": job} for i, job in enumerate(jobs)
            ],
        },
    )
    codes = []
    for i, job in enumerate(jobs):
        print(f"[sweep {i + 1}/{len(jobs)}] {' '.join(job)}", flush=True)
        run = compose_run([*job, f"run_dir={root / str(i)}", f"logger.wandb.group={group}"])
        codes.append(session.train(run))
        if codes[-1] in session.EXIT_CODES.values():  # interrupted: stop the sweep too
            break
    return max(codes)
