"""`rlpipe tune`: a hyperparameter search on Optuna (TPE sampling, median or successive-halving
pruning from the trials' validation curves), every trial a normal run folder.

    rlpipe tune experiment=NAME tune.trials=N [tune.KEY=VALUE ...] [key=value ...]
    rlpipe tune resume=TUNE_DIR [tune.trials=N] [tune.jobs=K ...]

The tune folder holds ``tune.json`` (the search: experiment, the trials' fixed overrides, the
space, the options), ``study.db`` (the Optuna study in SQLite: a killed search resumes from
it), ``trials/<number>/`` (each trial's run folder, all in one W&B group), ``trials.csv`` and
``best.yaml`` (the best trial as a preset: ``rlpipe train preset=TUNE_DIR/best.yaml``), both
rewritten after every trial. Bad input (an unknown key, an empty or inverted range, a
distribution Optuna does not know, a bad tune option) ends with one line before anything is
written. Parallel trials are workers on the one study: processes here (``tune.jobs``) or Ray
tasks (``tune.backend=ray``), each a loop of trials against the study's storage.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as dt
import json
import multiprocessing
import os
import signal
import socket
from collections.abc import Callable
from importlib import resources
from pathlib import Path

import numpy as np
import optuna

from rlpipe.config import (
    Composed,
    Param,
    RlpipeError,
    TuneConfig,
    compose_run,
    load_space,
    override_value,
    parse_space,
)
from rlpipe.run.fileio import write_json
from rlpipe.run.folder import RUNS_ROOT
from rlpipe.scale import processes

from .collectors import ray_init_config, require_ray
from .sweep import group_options
from .tune_results import closing_lines, write_results
from .tune_trials import Search, counted, rerun_cut_off, work

Train = Callable[[Composed], int]
NOT_FIXED = ("run_dir=", "logger.wandb.group=", "experiment=", "resume=")
"""Overrides a search sets per trial (or reads itself), never passed on as they are."""


def start_search(overrides: list[str], train: Train) -> int:
    """A new search: check everything, write tune.json and the study, run the trials."""
    options, rest = group_options(overrides, TuneConfig, "tune")
    if options.backend == "ray":
        require_ray("tune.backend")
    experiment = compose_run(rest).experiment  # the fixed config alone is valid
    fixed = [o for o in rest if not o.startswith(NOT_FIXED)]
    space = _space(options, experiment)
    check_space(space, [f"experiment={experiment}", *fixed])
    given = [o.split("=", 1)[1] for o in rest if o.startswith("run_dir=")]
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    root = (Path(given[-1]) if given else RUNS_ROOT / f"{experiment}-tune-{stamp}").resolve()
    if root.exists() and (not root.is_dir() or any(root.iterdir())):
        raise RlpipeError(
            f"run_dir={str(root)!r} already holds files; allowed: a new or empty folder for the "
            f"search (or rlpipe tune resume={str(root)!r} to continue one)"
        )
    groups = [o.split("=", 1)[1] for o in rest if o.startswith("logger.wandb.group=")]
    composed = compose_run([f"experiment={experiment}", *fixed])
    meta = {
        "experiment": experiment,
        "fixed": fixed,
        "space": {p.key: p.as_dict() for p in space},
        "options": dataclasses.asdict(options),
        "group": groups[-1] if groups else root.name,
        "study": root.name,
        "seed": composed.cfg.seed,
        "episodes": composed.cfg.eval.episodes,
        "created": dt.datetime.now().isoformat(timespec="seconds"),
    }
    try:
        (root / "trials").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise RlpipeError(f"run_dir={str(root)!r} cannot be created: {err.strerror}") from None
    write_json(root / "tune.json", meta)
    return _search(root, train)


def resume_search(tune_dir: str, overrides: list[str], train: Train) -> int:
    """Continue a stopped search: trials a kill cut off run again (same parameters, a new
    trial number); ``tune.KEY=VALUE`` may change the options (more trials, other jobs)."""
    root = Path(tune_dir).resolve()
    meta = read_meta(root)
    runs = [o for o in overrides if not o.startswith("tune.")]
    if runs:
        raise RlpipeError(
            f"{runs[0]!r} cannot change a search on resume; allowed: tune.KEY=VALUE options "
            "(tune.trials, tune.jobs, ...)"
        )
    options, _ = group_options(overrides, TuneConfig, "tune", base=meta["options"])
    if options.backend == "ray":
        require_ray("tune.backend")
    check_study(root, meta)
    with _lock(root):  # held before anything is written
        write_json(root / "tune.json", {**meta, "options": dataclasses.asdict(options)})
        return _search(root, train, recover=True, locked=True)


def read_meta(root: Path) -> dict:
    """A tune folder's tune.json; one line if the folder is not a tune folder."""
    try:
        meta = json.loads((root / "tune.json").read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError):
        meta = None
    needed = {"experiment", "options", "fixed", "space", "study", "seed", "group", "episodes"}
    if not isinstance(meta, dict) or not needed <= set(meta):
        raise RlpipeError(
            f"{str(root)!r} is not a tune folder (no readable tune.json); allowed: a folder "
            "written by `rlpipe tune`"
        )
    return meta


def _space(options: TuneConfig, experiment: str) -> list[Param]:
    if options.space is not None:
        return load_space(options.space)
    preset = resources.files("rlpipe.configs").joinpath("tune", f"{experiment}.yaml")
    if not preset.is_file():
        raise RlpipeError(
            f"experiment {experiment!r} has no search space in configs/tune/; allowed: "
            "tune.space=FILE (a YAML mapping KEY: {low: A, high: B} or KEY: {choices: [...]})"
        )
    return load_space(Path(str(preset)), f"configs/tune/{experiment}.yaml")


def check_space(space: list[Param], base: list[str]) -> None:
    """Every key of the space is a key of the run's config, and each bound or choice a value it
    takes (each composed as an override onto ``base``)."""
    for param in space:
        for value in param.samples():
            try:
                compose_run([*base, f"{param.key}={override_value(value)}"])
            except RlpipeError as err:
                raise RlpipeError(f"tune.space {param.key}: {err}") from None


def search_of(root: Path, meta: dict) -> Search:
    return Search(
        root=str(root),
        experiment=meta["experiment"],
        fixed=[f"experiment={meta['experiment']}", *meta["fixed"]],
        space=parse_space(meta["space"], "tune.json space"),
        trials=meta["options"]["trials"],
        group=meta["group"],
        episodes=meta["episodes"],
    )


def load_study(root: Path, meta: dict, worker: int = 0) -> optuna.Study:
    """The search's Optuna study, with a TPE sampler seeded for this worker and the number of
    trials already run (so that no two workers, nor a resume, draw the same random trials)."""
    options = meta["options"]
    storage = _storage(root, options)
    previous = (
        optuna.load_study(study_name=meta["study"], storage=storage)
        if _has(storage, meta["study"])
        else None
    )
    done = len(previous.trials) if previous is not None else 0
    seed = int(np.random.SeedSequence([meta["seed"], worker, done]).generate_state(1)[0])
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=options["random_trials"])
    pruners = {
        "median": lambda: optuna.pruners.MedianPruner(
            n_startup_trials=options["startup_trials"], n_warmup_steps=options["warmup_frames"]
        ),
        "halving": optuna.pruners.SuccessiveHalvingPruner,
        "none": optuna.pruners.NopPruner,
    }
    return optuna.create_study(
        storage=storage,
        study_name=meta["study"],
        direction="maximize",
        sampler=sampler,
        pruner=pruners[options["pruner"]](),
        load_if_exists=True,
    )


def _storage(root: Path, options: dict) -> optuna.storages.RDBStorage:
    url = options["storage"] or f"sqlite:///{root / 'study.db'}"
    timeout = {"connect_args": {"timeout": 60}} if url.startswith("sqlite") else None
    return optuna.storages.RDBStorage(url, engine_kwargs=timeout)


SQLITE_HEADER = b"SQLite format 3\x00"


def check_study(root: Path, meta: dict) -> None:
    """A stopped search's study, before a resume touches it: an SQLite file (or the storage
    tune.storage names) that holds the search's study; one line naming it if not."""
    options = meta["options"]
    where = options["storage"] or str(root / "study.db")
    db = root / "study.db"
    if options["storage"] is None and (
        not db.is_file() or db.read_bytes()[: len(SQLITE_HEADER)] != SQLITE_HEADER
    ):
        problem = "not an SQLite database"
    else:
        import sqlalchemy

        try:
            found = _has(_storage(root, options), meta["study"])
        except sqlalchemy.exc.SQLAlchemyError as err:
            problem = str(getattr(err, "orig", err)).splitlines()[0]
        else:
            problem = None if found else f"no study {meta['study']!r}"
    if problem is not None:
        raise RlpipeError(
            f"tune folder {str(root)!r}: the study {where!r} is unreadable ({problem}); "
            "allowed: the study.db `rlpipe tune` writes (or a new search)"
        )


def _has(storage, name: str) -> bool:
    return any(s.study_name == name for s in storage.get_all_studies())


def _search(root: Path, train: Train, recover: bool = False, locked: bool = False) -> int:
    optuna.logging.set_verbosity(optuna.logging.WARNING)  # rlpipe prints its own line a trial
    meta = read_meta(root)
    with contextlib.nullcontext() if locked else _lock(root):
        study = load_study(root, meta)
        if recover:
            for trial in study.get_trials(states=(optuna.trial.TrialState.RUNNING,)):
                study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
                rerun_cut_off(study, trial.number, trial.params)
                print(f"[tune] trial {trial.number} was cut off: it runs again", flush=True)
        search, options = search_of(root, meta), meta["options"]
        finished, _ = counted(study)
        print(f"[tune] {root}: {finished} of {search.trials} trials done", flush=True)
        if options["backend"] == "ray":
            code = _ray_workers(root, train, options)
        elif options["jobs"] > 1:
            code = _local_workers(root, train, options["jobs"])
        else:
            code = work(study, search, train, after=lambda: write_results(root, study, meta))
        write_results(root, study, meta)
    print("\n".join(closing_lines(root, study, meta)), flush=True)
    return code


def worker(
    root: str, train: Train, index: int, parent_alive: Callable[[], bool] | None = None
) -> int:
    """One worker of a search (a process here or a Ray task): trials until enough are done, or
    until ``parent_alive()`` says the search that started it is gone."""
    meta = read_meta(Path(root))
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = load_study(Path(root), meta, worker=index)
    search = search_of(Path(root), meta)
    return work(study, search, train, lambda: write_results(root, study, meta), parent_alive)


def _worker_process(root: str, train: Train, index: int) -> None:
    # the search's process, by its sentinel (a forkserver's worker is not its child)
    parent = multiprocessing.parent_process()
    raise SystemExit(worker(root, train, index, parent_alive=parent.is_alive))


def _local_workers(root: Path, train: Train, jobs: int) -> int:
    context = processes.context()
    workers = [
        context.Process(target=_worker_process, args=(str(root), train, k), daemon=False)
        for k in range(1, jobs + 1)
    ]
    for process in workers:
        process.start()
    # Ctrl-C reaches the workers (one process group): their runs stop, this one waits for them.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        for process in workers:
            process.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    return max(process.exitcode or 0 for process in workers)


def _ray_workers(root: Path, train: Train, options: dict) -> int:
    import ray

    started = not ray.is_initialized()
    if started:
        ray.init(**ray_init_config(options["ray_address"]))
    try:
        task = ray.remote(num_cpus=options["cpus_per_trial"], max_retries=0)(worker)
        return max(
            ray.get([task.remote(str(root), train, k) for k in range(1, options["jobs"] + 1)])
        )
    finally:
        if started:
            ray.shutdown()


class _lock:
    """tune.lock while a search runs here: a second `rlpipe tune` on the folder is refused while
    the first one lives (a lock left by a killed search is taken over)."""

    def __init__(self, root: Path):
        self.path = root / "tune.lock"

    def refuse_if_held(self) -> None:
        try:
            held = json.loads(self.path.read_text())
        except (OSError, json.JSONDecodeError):
            held = None
        if held and held.get("host") == socket.gethostname() and _alive(held.get("pid")):
            raise RlpipeError(
                f"{self.path.parent} is being searched by process {held['pid']}; allowed: "
                "resume a search that has stopped"
            )

    def __enter__(self) -> None:
        self.refuse_if_held()
        write_json(self.path, {"host": socket.gethostname(), "pid": os.getpid()})

    def __exit__(self, *exc) -> None:
        self.path.unlink(missing_ok=True)


def _alive(pid) -> bool:
    if not isinstance(pid, int) or pid == os.getpid():
        return False
    try:
        return "rlpipe" in Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
    except OSError:
        return False
