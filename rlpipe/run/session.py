"""A training run's lifecycle, shared by every algorithm family.

``train(composed)`` creates (or reopens) the run folder, builds the ``Session`` a training loop
talks to, calls the algorithm's ``train(session)`` and writes summary.json. The loop itself
stays in the algorithm's module (collect, update, evaluate, log, checkpoint), readable top to
bottom; the session only does the bookkeeping every loop needs.
"""

from __future__ import annotations

import contextlib
import contextvars
import signal
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import torch

from rlpipe.config import Composed, RlpipeError, compose_run

from . import checkpoint
from .bookkeeping import NonFiniteError
from .closing import closing_lines
from .folder import RunFolder
from .progress import RunState
from .seeding import seed_everything
from .tracking import Tracker

EXIT_CODES = {signal.SIGINT: 130, signal.SIGTERM: 143}

ValidationHook = Callable[[int, tuple[float, ...]], str | None]
"""Called after each validation with (frames, the best validation score so far, as
Protocol.score defines it); a returned reason (e.g. "pruned") ends the run there, as a signal
would, and is recorded as summary.json's run/stopped_by."""
_VALIDATION_HOOK: contextvars.ContextVar[ValidationHook | None] = contextvars.ContextVar(
    "validation_hook", default=None
)


@contextlib.contextmanager
def observing_validations(hook: ValidationHook) -> Iterator[None]:
    """Runs started inside the block call ``hook`` after each validation (`rlpipe tune`
    reports its trials' curves to the pruner this way)."""
    token = _VALIDATION_HOOK.set(hook)
    try:
        yield
    finally:
        _VALIDATION_HOOK.reset(token)


@dataclass(frozen=True)
class Algorithm:
    """A training loop, the policy its checkpoint holds, and the envs it runs on."""

    train: Callable[..., dict]
    policy: Callable[..., Any]
    envs: tuple[str, ...] | None = None
    """env.name values it accepts; None: any env."""
    relative_goal: bool = False
    """Measures policy iteration on finite worlds, so eval.goal_fraction can set its goal."""
    discrete_actions: bool = False
    """Needs discrete actions (a Q-value per action)."""
    remote_collection: bool = False
    """Learns from batches other processes collect (collector.workers > 1, backend ray)."""
    any_device: bool = False
    """Its learner runs on device=cuda (or auto) as well as on the CPU."""
    training_returns: bool = True
    """Keeps the returns of its training episodes (what eval.goal_on=train_last_100 reads)."""


class Session:
    """Config, run folder, tracker, checkpoints, timing and stop requests of one run."""

    def __init__(
        self,
        composed: Composed,
        run: RunFolder,
        algorithm: Algorithm,
        resume: dict[str, Any] | None = None,
    ):
        self.composed, self.cfg, self.run = composed, composed.cfg, run
        self.algorithm = algorithm
        self.experiment = composed.experiment
        self.resume = resume
        """The checkpoint a resumed run continues from (checkpoint.load's payload, with its
        "path"); None for a new run."""
        self._time_offset = resume["time_s"] if resume else 0.0
        self._t0 = time.perf_counter()
        self.signal: int | None = None
        self.stopped_by: str | None = None
        """Why the run was asked to stop early by its validation hook (None: it was not)."""
        self.on_validation: ValidationHook | None = _VALIDATION_HOOK.get()
        self.state = RunState(goal_return=self.cfg.eval.goal_return)
        """The run state (progress.RunState), the one place its counters and goal live."""
        self.modules: dict[str, checkpoint.Stateful] = {}
        """What every checkpoint holds besides the run state (``checkpointed``)."""
        if resume:
            with checkpoint.restoring(resume["path"]):
                self.state.load_state_dict(resume["run"])
            self.state.progress.resumes += 1
        self.tracker = Tracker(
            run,
            self.cfg.logger,
            self.experiment,
            config=_container(composed),
            total_frames=self.cfg.collector.total_frames,
            start_frames=self.state.progress.frames,
            # a resume keeps the rows up to its checkpoint's frame (none without one)
            resume_step=self.state.progress.frames if self.cfg.resume else None,
        )
        torch.set_num_threads(self.cfg.threads)
        seed_everything(self.cfg.seed)
        if resume:
            with checkpoint.restoring(resume["path"]):
                checkpoint.set_rng_state(resume["rng"])

    # ------------------------------------------------------------ time and stopping
    def elapsed(self) -> float:
        """Training seconds, including those before a resume."""
        return self._time_offset + time.perf_counter() - self._t0

    def stop_requested(self) -> bool:
        """True after SIGINT or SIGTERM, or once the validation hook asked to stop: the loop
        saves a final checkpoint and returns."""
        return self.signal is not None or self.stopped_by is not None

    def validated(self, frames: int, best: tuple[float, ...]) -> None:
        """After a validation: tell the hook (if any), which may end the run here."""
        if self.on_validation is not None and self.stopped_by is None:
            self.stopped_by = self.on_validation(frames, best)

    def _on_signal(self, signum, frame) -> None:
        if self.signal is not None:  # a second Ctrl-C: stop at once
            raise KeyboardInterrupt
        self.signal = signum

    def checkpointed(
        self, modules: dict[str, checkpoint.Stateful], optional: tuple[str, ...] = ()
    ) -> None:
        """The modules every checkpoint holds from now on, each under its name (anything with
        state_dict and load_state_dict); on a resume each is first loaded from the checkpoint
        (checkpoint.load_modules: ``optional`` ones may be missing from it)."""
        self.modules = modules
        if self.resume is not None:
            path = self.resume["path"]
            checkpoint.load_modules(modules, self.resume["modules"], path, optional)

    @contextlib.contextmanager
    def evaluating(self):
        """Time spent inside is evaluation: goal/train_seconds leaves it out."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.state.eval_seconds += time.perf_counter() - t0

    # ------------------------------------------------------------ reporting
    @property
    def solve_at(self) -> float | None:
        """The training return whose last-100 average is the lecture lab's "solved"
        (eval.goal_on=train_last_100: its policy is then confirmed on held-out episodes)."""
        return self.state.goal_return if self.cfg.eval.goal_on == "train_last_100" else None

    def log(self, metrics: dict[str, float], frames: int) -> None:
        """Record metrics at ``frames``."""
        self.tracker.log(metrics, frames)
        self.tracker.progress(frames)

    def record(self, figures: dict[str, float], frames: int, prefix: str | None = None) -> None:
        """Log evaluation figures at ``frames``; ``prefix`` renames their eval/* keys (final/*
        for the test evaluation, so that it never overwrites a validation logged at the same
        step)."""
        if prefix is not None:
            figures = {
                (prefix + "/" + k.removeprefix("eval/") if k.startswith("eval/") else k): v
                for k, v in figures.items()
            }
        elapsed = self.elapsed()
        clocks = {"time/elapsed_s": elapsed, "time/train_s": elapsed - self.state.eval_seconds}
        self.log({**figures, **clocks}, frames)

    def save(self, frames: int, kind: str = "step", score: dict[str, Any] | None = None) -> None:
        """Checkpoint the run state and the modules at ``frames`` as ``kind`` (step, best,
        confirmed; checkpoint.py); the metrics so far are flushed first."""
        self.tracker.flush()
        checkpoint.save(
            self.run.checkpoints,
            self.experiment,
            frames,
            self.elapsed(),
            self.state.state_dict(),
            self.modules,
            keep=self.cfg.checkpoint.keep,
            kind=kind,
            score=score,
        )


def train(composed: Composed, algorithm: Algorithm) -> int:
    """Run an experiment with ``algorithm`` to the end (rlpipe.algos.registry.train_run picks
    and checks it); returns the process exit code."""
    resume_dir = composed.cfg.resume
    if resume_dir:
        run = RunFolder.open(resume_dir)
        checkpoint.remove_partial_writes(run.checkpoints)  # left by a kill during a save
        newest = checkpoint.newest(run.checkpoints)
        payload = checkpoint.load(newest, composed.experiment) if newest else None
        if payload is not None:
            payload["path"] = newest
    else:
        run, payload = RunFolder.create(composed), None
    with run.discard_on_error() if not resume_dir else contextlib.nullcontext():
        session = Session(composed, run, algorithm, payload)
    handlers = {s: signal.signal(s, session._on_signal) for s in EXIT_CODES}
    try:
        # A run that fails before it has logged or saved anything leaves no folder behind.
        with (
            run.discard_on_error(unless_started=True)
            if not resume_dir
            else (contextlib.nullcontext())
        ):
            try:
                result = algorithm.train(session)
            except NonFiniteError as err:
                session.tracker.flush()  # the metrics up to the failure stay in metrics.csv
                kept = checkpoint.latest(run.checkpoints)
                raise NonFiniteError(
                    f"{err}; the run stopped, its last good checkpoint: {kept or 'none yet'}"
                ) from None
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)
    summary = {**result, **session.state.summary()}
    summary["time/total_s"] = session.elapsed()
    # less evaluations
    summary["time/train_s"] = summary["time/total_s"] - session.state.eval_seconds
    if session.signal is not None:
        summary["run/interrupted_by"] = signal.Signals(session.signal).name
    if session.stopped_by is not None:
        summary["run/stopped_by"] = session.stopped_by
    run.write_summary(summary)
    session.tracker.close(summary)
    print("\n".join(closing_lines(composed, summary, str(run.path))), flush=True)
    return EXIT_CODES.get(session.signal, 0)


def compose_resume(run_dir: str, overrides: list[str]) -> Composed:
    """The config of an existing run, with further overrides (e.g. more total frames)."""
    run = RunFolder.open(run_dir)
    meta = run.meta()
    kept = [
        o for o in meta["overrides"] if o.split("=")[0].lstrip("+") not in ("run_dir", "resume")
    ]
    composed = compose_run(
        [
            f"experiment={meta['experiment']}",
            *kept,
            *overrides,
            f"run_dir={run_dir}",
            f"resume={run_dir}",
        ]
    )
    composed.overrides = kept + list(overrides)
    return composed


def _container(composed: Composed) -> dict[str, Any]:
    from omegaconf import OmegaConf

    return OmegaConf.to_container(composed.resolved, resolve=True)


__all__ = [
    "EXIT_CODES",
    "Algorithm",
    "RlpipeError",
    "Session",
    "ValidationHook",
    "compose_resume",
    "observing_validations",
    "train",
]
