"""Pieces every frame-collecting training loop shares (DQN, REINFORCE, A2C/PPO): episode
returns on the training env, the evaluation env, and the bookkeeping between two batches (log,
evaluate, checkpoint, stop) and at the end (final checkpoint, evaluation with videos, summary).
The learning stays in each algorithm's loop (collect, update), readable top to bottom.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator

import torch
from torchrl.envs import EnvBase

from rlpipe.config import RlpipeError

from .evaluate import recorded_episodes, run_episodes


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


def final_evaluation(session, actor, eval_env, frames: int) -> dict:
    """The final greedy evaluation, with videos of its first episodes where the env renders
    (saved in the run's videos/ and logged to W&B); returns its eval/* summary, with
    ``video/skipped`` naming the cause where videos were asked for and could not be made."""
    cfg = session.cfg
    with session.evaluating():
        final = recorded_episodes(
            eval_env, actor, cfg.eval.episodes, cfg.eval.video_episodes, session.run.videos, "final"
        )
    for i, path in enumerate(final.videos):
        session.tracker.wandb.log_video(f"eval/video_{i}", str(path), frames)
    skipped = {"video/skipped": final.skipped} if final.skipped else {}
    return {**final.stats.summary(), **skipped}


class Bookkeeping:
    """What a loop does after each collected batch besides learning: a row of training
    statistics every ``logger.every_frames``, a greedy evaluation every ``eval.every_frames``
    (with ``reference`` figures beside it), a checkpoint every ``checkpoint.every_frames``; and
    whether to stop (the goal met with ``eval.stop_at_goal``, a signal, ``total_frames``).

    ``progress`` is the loop's own counter dict ("frames", "episodes", "updates", ...), read
    when logging; ``state(frames)`` builds the checkpoint.
    """

    def __init__(
        self,
        session,
        actor,
        eval_env: EnvBase,
        window,
        progress: dict,
        state: Callable[[int], dict],
        reference: dict | None = None,
    ):
        self.session, self.actor, self.eval_env = session, actor, eval_env
        self.window, self.progress, self.state = window, progress, state
        self.reference = reference or {}
        self.schedule = Schedule(session.cfg, progress["frames"])
        self.tick, self.tick_frames = time.perf_counter(), progress["frames"]
        self.reached = False

    def after_batch(self, frames: int, metrics: dict | None = None) -> bool:
        """Log, evaluate and checkpoint where due (``metrics`` join the log row); True when
        the loop should stop."""
        session, cfg = self.session, self.session.cfg
        if self.schedule.due("log", frames):
            now = time.perf_counter()
            row = {
                **self.window.flush(),
                **(metrics or {}),
                "train/updates": self.progress["updates"],
                "train/episodes": self.progress["episodes"],
                "time/fps": (frames - self.tick_frames) / (now - self.tick),
            }
            self.reached |= session.log(row, frames)
            self.tick, self.tick_frames = now, frames
        if self.schedule.due("eval", frames):
            with session.evaluating():
                stats = run_episodes(self.eval_env, self.actor, cfg.eval.episodes)
            row = {**stats.summary(), **self.reference, "train/episodes": self.progress["episodes"]}
            self.reached |= session.record_eval(row, frames)  # train/episodes: goal/episodes
        if self.schedule.due("save", frames):
            session.save(frames, self.state(frames))
        if (self.reached and cfg.eval.stop_at_goal) or session.stop_requested():
            return True
        return frames >= cfg.collector.total_frames

    def finish(self, frames: int, extra: dict | None = None) -> dict:
        """The final checkpoint and evaluation; returns the run's summary (``extra`` and the
        reference figures included); its scalar eval/* figures are logged at ``frames`` as
        final/* (Session.record_eval)."""
        session = self.session
        session.save(frames, self.state(frames))
        summary = {
            **final_evaluation(session, self.actor, self.eval_env, frames),
            **self.reference,
            "train/frames": frames,
            "train/updates": self.progress["updates"],
            "train/episodes": self.progress["episodes"],
            **(extra or {}),
        }
        figures = {k: v for k, v in summary.items() if k.startswith("eval/")}
        scalars = {k: v for k, v in figures.items() if not isinstance(v, list)}
        session.record_eval(
            {**scalars, "train/episodes": self.progress["episodes"]}, frames, final=True
        )
        return summary
