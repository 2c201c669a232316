"""Pieces every frame-collecting training loop shares (DQN, REINFORCE, A2C/PPO): the bookkeeping
between two batches (log, validate, checkpoint, stop) and at the end (final checkpoint, the test
evaluation of the delivered policy with videos, summary), and the non-finite checks. The learning
stays in each algorithm's loop (collect, update), readable top to bottom.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator

import torch

from rlpipe.config import RlpipeError

from .protocol import Protocol


class NonFiniteError(RlpipeError):
    """The loss or the gradient became NaN or infinite (a failure of the run, not of its input:
    exit code 1). The step is never applied, so the parameters and the last checkpoint stay
    finite."""

    exit_code = 1


def first_nonfinite(values: dict[str, torch.Tensor]) -> str | None:
    """The name of the first NaN or infinite value in ``values`` (metric name -> tensor)."""
    return next((name for name, v in values.items() if not torch.isfinite(v).all()), None)


def refuse_nonfinite(values: dict[str, torch.Tensor], advice: str) -> None:
    """Raise NonFiniteError naming the metric if any value is NaN or infinite."""
    bad = first_nonfinite(values)
    if bad is not None:
        raise NonFiniteError(
            f"{bad} is {float(values[bad].detach().reshape(-1)[0])}; allowed: finite values "
            f"({advice})"
        )


@contextlib.contextmanager
def at_frame(frames: int) -> Iterator[None]:
    """A NonFiniteError raised inside names the frame count (the metrics' step) it happened at."""
    try:
        yield
    except NonFiniteError as err:
        raise NonFiniteError(f"at frame {frames}: {err}") from None


def next_due(frames: int, every: int) -> int:
    """The first multiple of ``every`` after ``frames``."""
    return (frames // every + 1) * every


class Schedule:
    """When a loop next logs, evaluates and checkpoints (every K collected frames of each,
    counted from the run's start, so a resumed run keeps the same rhythm)."""

    def __init__(self, cfg, frames: int):
        self.every = {
            "log": cfg.logger.every_frames,
            "eval": cfg.eval.every_frames,
            "save": cfg.checkpoint.every_frames,
        }
        self.next = {what: next_due(frames, every) for what, every in self.every.items()}

    def due(self, what: str, frames: int) -> bool:
        """True once ``frames`` reaches the next ``what`` (then schedules the one after)."""
        if frames < self.next[what]:
            return False
        self.next[what] = next_due(frames, self.every[what])
        return True


class Bookkeeping:
    """What a loop does after each collected batch besides learning: a row of training
    statistics every ``logger.every_frames``, a validation every ``eval.every_frames`` (with
    ``reference`` figures beside it; the best checkpoint and confirmed goals follow from it,
    protocol.py), a checkpoint every ``checkpoint.every_frames`` (the run state and the modules
    the loop named with ``session.checkpointed``); and whether to stop (the goal confirmed with
    ``eval.stop_at_goal``, a signal, ``total_frames``). The counters it logs are the run
    state's (``session.state.progress``)."""

    def __init__(self, session, actor, window, reference: dict | None = None):
        self.session, self.actor, self.window = session, actor, window
        self.state, self.progress = session.state, session.state.progress
        self.reference = reference or {}
        self.protocol = Protocol(session)
        self.schedule = Schedule(session.cfg, self.progress.frames)
        self.tick, self.tick_frames = time.perf_counter(), self.progress.frames
        self.validated_at: int | None = None

    def after_batch(self, frames: int, metrics: dict | None = None) -> bool:
        """Log, validate and checkpoint where due (``metrics`` join the log row); True when
        the loop should stop."""
        session, cfg = self.session, self.session.cfg
        if self.schedule.due("log", frames):
            now = time.perf_counter()
            row = {
                **self.window.flush(),
                **(metrics or {}),
                "train/updates": self.progress.updates,
                "train/episodes": self.progress.episodes,
                "time/fps": (frames - self.tick_frames) / (now - self.tick),
            }
            session.log(row, frames)
            self.tick, self.tick_frames = now, frames
        # The lab's criterion, met in this batch (nothing else calls for a confirmation with
        # eval.goal_on=train_last_100, so none was tried before it).
        solved_now = self.state.solved is not None and self.state.confirmations == 0
        if solved_now:
            self.protocol.confirm(self.actor, frames, self._extra())
        if self.schedule.due("eval", frames):
            self.validate(frames)
            if not solved_now:
                self.reconfirm(frames)
        if self.schedule.due("save", frames):
            session.save(frames)
        if (self.protocol.confirmed and cfg.eval.stop_at_goal) or session.stop_requested():
            return True
        return frames >= cfg.collector.total_frames

    def validate(self, frames: int) -> None:
        self.protocol.validate(self.actor, frames, {**self.reference, **self._extra()})
        self.validated_at = frames

    def reconfirm(self, frames: int) -> None:
        """After the lab's criterion and a failed confirmation: at each validation where the
        last 100 training episodes still average the goal, the policy is confirmed afresh on new
        held-out episodes (as a later crossing is with eval.goal_on=eval)."""
        solved = self.state.solved is not None
        if solved and not self.protocol.confirmed and self.window.criterion_holds():
            self.protocol.confirm(self.actor, frames, self._extra())

    def _extra(self) -> dict:
        return {"train/episodes": self.progress.episodes}  # for goal/episodes

    def finish(self, frames: int, extra: dict | None = None) -> dict:
        """A validation of the final policy (it may be the best), the final checkpoint (the
        last written at ``frames``, so a resume from it knows that validation) and the test
        evaluation of the delivered policy; returns the run's summary (``extra`` and the
        reference figures included)."""
        session = self.session
        if self.validated_at != frames and not session.stop_requested():
            self.validate(frames)
        session.save(frames)
        algorithm, cfg = session.algorithm, session.cfg
        final = self.protocol.final(
            frames, lambda modules, env: algorithm.policy(cfg, modules, env)
        )
        return {
            **final,
            **self.reference,
            "train/frames": frames,
            "train/updates": self.progress.updates,
            "train/episodes": self.progress.episodes,
            **(extra or {}),
        }
