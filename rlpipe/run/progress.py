"""Where a run stands, in one typed place (``RunState``): its counters, its recent training
returns, its goal and the way there (the lab's criterion, the first crossing, the
confirmations, the best validation score). The Session owns it (``session.state``); the loop
advances the counters, the collectors read where a resumed run starts, the bookkeeping and the
protocol record what they decide in it, and every checkpoint holds its ``state_dict()`` under
"run" (checkpoint.py)."""

from __future__ import annotations

import dataclasses
from collections import deque

RECENT_EPISODES = 100
"""Episodes in the lecture lab's "solved" average (train/return_last_100)."""


@dataclasses.dataclass
class Progress:
    frames: int = 0
    """Frames collected so far (a resumed run continues the count)."""
    episodes: int = 0
    """Training episodes finished."""
    updates: int = 0
    """Gradient steps applied (skipped non-finite batches not counted)."""
    debt: float = 0.0
    """DQN: the fraction of an update owed (algo.updates_per_batch below 1 accumulates)."""
    resumes: int = 0
    """Times the run was resumed from a checkpoint."""


@dataclasses.dataclass
class RunState:
    """Where a run stands (the module's docstring says who reads and writes what)."""

    progress: Progress = dataclasses.field(default_factory=Progress)
    recent: deque[float] = dataclasses.field(default_factory=lambda: deque(maxlen=RECENT_EPISODES))
    """The last 100 training episode returns (parts.episodes.Window adds them)."""
    solved: tuple[int, int] | None = None
    """The lab's criterion (eval.goal_on=train_last_100): (episodes, frames) of the first episode
    after which the last 100 averaged the goal; summary.json's solved/*."""
    first_crossing: dict[str, float] = dataclasses.field(default_factory=dict)
    """first_crossing/frames and /seconds: when a goal was first worth confirming."""
    confirmations: int = 0
    """Confirmations tried (each on fresh held-out episodes); summary.json's confirm/attempts."""
    goal: dict[str, float] = dataclasses.field(default_factory=dict)
    """goal/*: when and how the goal was confirmed (empty until it is)."""
    best_score: tuple[float, ...] | None = None
    """The best validation score so far (Protocol.score), the best checkpoint's."""
    eval_seconds: float = 0.0
    """Seconds spent evaluating (goal/train_seconds and time/train_s leave them out)."""
    goal_return: float | None = None
    """The goal's mean return: eval.goal_return, or what an algorithm measures for it
    (eval.goal_fraction). Not saved: it follows from the config on every start."""

    @property
    def confirmed(self) -> bool:
        return "goal/frames" in self.goal

    def summary(self) -> dict[str, float]:
        """summary.json's goal/*, first_crossing/*, confirm/attempts and solved/*."""
        solved = {}
        if self.solved is not None:
            solved = {"solved/episodes": self.solved[0], "solved/frames": self.solved[1]}
        attempts = {"confirm/attempts": self.confirmations} if self.confirmations else {}
        return {**solved, **self.first_crossing, **attempts, **self.goal}

    def state_dict(self) -> dict:
        return {
            "progress": dataclasses.asdict(self.progress),
            "recent": list(self.recent),
            "solved": None if self.solved is None else list(self.solved),
            "first_crossing": dict(self.first_crossing),
            "confirmations": self.confirmations,
            "goal": dict(self.goal),
            "best_score": None if self.best_score is None else list(self.best_score),
            "eval_seconds": self.eval_seconds,
        }

    def load_state_dict(self, saved: dict) -> None:
        """A checkpoint's run state (every key is required: KeyError names a missing one)."""
        for field in dataclasses.fields(Progress):
            kind = type(getattr(self.progress, field.name))
            setattr(self.progress, field.name, kind(saved["progress"][field.name]))
        self.recent.clear()
        self.recent.extend(float(r) for r in saved["recent"])
        self.solved = None if saved["solved"] is None else tuple(saved["solved"])
        self.first_crossing = dict(saved["first_crossing"])
        self.confirmations = int(saved["confirmations"])
        self.goal = dict(saved["goal"])
        self.best_score = None if saved["best_score"] is None else tuple(saved["best_score"])
        self.eval_seconds = float(saved["eval_seconds"])
