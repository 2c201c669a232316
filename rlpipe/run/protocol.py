"""The evaluation protocol: three kinds of episodes, the best checkpoint, confirmed goals, and the
delivered policy.

- **Validation** (``eval.episodes``, stream "validation"): the periodic greedy evaluations. The
  same episodes every time, so that checkpoints compare on equal terms; they decide what is
  kept (the best checkpoint) and when a goal is worth confirming. Logged as ``eval/*``.
- **Confirmation** (``eval.confirm_episodes``, stream "confirm" k): when a validation first
  meets the goal, the policy plays fresh held-out episodes; the goal counts only if they meet it
  too (``goal/*`` in summary.json), else training goes on and the next crossing is confirmed on
  new episodes. With eval.goal_on=train_last_100 the training episodes' last-100 average calls
  for it instead (bookkeeping.Bookkeeping). Logged as ``confirm/*``.
- **Test** (``eval.test_episodes``, stream "test"): the final evaluation of the delivered policy
  (summary.json's ``eval/*``, logged as ``final/*``) and `rlpipe eval`; used for no decision.

The delivered policy is the confirmed checkpoint, else the best by validation, else the newest
(checkpoint.delivered). Rates carry Wilson 95% intervals, mean returns bootstrap ones.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from torchrl.envs import EnvBase

from . import checkpoint, worlds
from .evaluate import recorded_episodes, run_episodes
from .seeding import stream

Policy = Callable[[Any], Any]


class Protocol:
    """Validation, confirmation and test episodes of one run (see the module's docstring). What
    they decide (the best score, the confirmations, the goal) goes to the run state,
    ``session.state``; the best and confirmed checkpoints are ``session.save``'s."""

    def __init__(self, session):
        self.session, self.cfg, self.state = session, session.cfg, session.state
        ev = self.cfg.eval
        self.validation_env = worlds.episodes_env(self.cfg, "validation", ev.episodes)

    # ------------------------------------------------------------ scores and goals
    def score(self, figures: dict[str, float], prefix: str = "eval") -> tuple[float, ...]:
        """What "best" means: the success rate, then the mean return, where the goal asks for
        a success rate; else the mean return."""
        mean = figures[f"{prefix}/mean_return"]
        rate = figures.get(f"{prefix}/success_rate")
        if self.cfg.eval.goal_success_rate is not None and rate is not None:
            return (rate, mean)
        return (mean,)

    def meets_goal(self, figures: dict[str, float], prefix: str) -> bool:
        """Whether ``prefix/*`` figures meet the goal (mean return and/or success rate)."""
        ev, goal_return = self.cfg.eval, self.state.goal_return
        if goal_return is None and ev.goal_success_rate is None:
            return False
        if goal_return is not None and figures[f"{prefix}/mean_return"] < goal_return:
            return False
        if ev.goal_success_rate is not None:
            rate = figures.get(f"{prefix}/success_rate")
            return rate is not None and rate >= ev.goal_success_rate
        return True

    @property
    def confirmed(self) -> bool:
        return self.state.confirmed

    # ------------------------------------------------------------ the three kinds
    def validate(self, policy: Policy, frames: int, extra: dict | None = None) -> bool:
        """A validation evaluation at ``frames`` (logged, with ``extra`` beside it); a better
        score than any before saves the best checkpoint; a first crossing of the goal is
        confirmed (eval.goal_on=eval; with train_last_100 the training returns call for it).
        True once the goal is confirmed."""
        session = self.session
        with session.evaluating():
            worlds.reseed(self.validation_env, stream(self.cfg.seed, "validation"))
            figures = run_episodes(self.validation_env, policy, self.cfg.eval.episodes).summary()
        session.record(figures | (extra or {}), frames)
        score, state = self.score(figures), self.state
        if state.best_score is None or score > state.best_score:
            state.best_score = score
            session.save(frames, kind="best", score=_score(score, figures))
        calls = self.cfg.eval.goal_on == "eval"  # else only the lab's criterion calls for one
        if calls and not self.confirmed and self.meets_goal(figures, "eval"):
            self.confirm(policy, frames, extra)
        session.validated(frames, state.best_score)
        return self.confirmed

    def confirm(self, policy: Policy, frames: int, extra: dict | None = None) -> bool:
        """Play ``eval.confirm_episodes`` fresh held-out episodes: the goal counts if they meet
        it (the confirmed checkpoint is saved and ``goal/*`` recorded)."""
        session, state, ev, extra = self.session, self.state, self.cfg.eval, extra or {}
        if not state.first_crossing:
            state.first_crossing = {
                "first_crossing/frames": frames,
                "first_crossing/seconds": session.elapsed(),
            }
        env = worlds.episodes_env(self.cfg, "confirm", ev.confirm_episodes, state.confirmations)
        state.confirmations += 1
        try:
            with session.evaluating():
                figures = run_episodes(env, policy, ev.confirm_episodes).summary("confirm")
        finally:
            env.close()
        session.record(figures, frames)
        if not self.meets_goal(figures, "confirm"):
            return False
        state.goal = {
            "goal/frames": frames,
            "goal/seconds": session.elapsed(),
            "goal/train_seconds": session.elapsed() - state.eval_seconds,
            "goal/confirmations": state.confirmations,
            **{"goal/" + k.replace("/", "_"): v for k, v in figures.items()},
            **({"goal/episodes": extra["train/episodes"]} if "train/episodes" in extra else {}),
        }
        score = _score(self.score(figures, "confirm"), figures)
        session.save(frames, kind="confirmed", score=score)
        return True

    def final(self, frames: int, policy_of: Callable[[dict, EnvBase], Policy]) -> dict:
        """The test evaluation of the delivered policy (``policy_of(modules, env)`` rebuilds it
        from its checkpoint's modules), with videos of its first episodes; summary.json's eval/*
        figures, ``delivered/*`` naming the checkpoint, and ``video/skipped`` where videos were
        asked for and could not be made."""
        session, ev = self.session, self.cfg.eval
        path = checkpoint.delivered(session.run.checkpoints)
        payload = checkpoint.load(path)
        env = worlds.episodes_env(self.cfg, "test", ev.test_episodes)
        try:
            policy = policy_of(payload["modules"], env)
            with session.evaluating():
                done = recorded_episodes(
                    env, policy, ev.test_episodes, ev.video_episodes, session.run.videos, "final"
                )
        finally:
            env.close()
        for i, video in enumerate(done.videos):
            session.tracker.wandb.log_video(f"eval/video_{i}", str(video), frames)
        figures = done.stats.summary()
        session.record(figures, frames, prefix="final")
        delivered = {"delivered/kind": payload["kind"], "delivered/frames": payload["frames"]}
        skipped = {"video/skipped": done.skipped} if done.skipped else {}
        return {**figures, **delivered, **skipped}


def _score(score: tuple[float, ...], figures: dict[str, Any]) -> dict[str, Any]:
    return {"score": list(score), **figures}
