"""What the two on-policy families (REINFORCE, A2C/PPO) share around their loops: the optimizer,
the counters and statistics restored on resume, the collector, the bookkeeping, and the policy a
checkpoint holds. The learning stays in each family's loop."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch.optim.lr_scheduler import LRScheduler
from torchrl.envs import EnvBase
from torchrl.modules import ProbabilisticActor

from rlpipe.parts.episodes import Window
from rlpipe.parts.nets import policy_actor
from rlpipe.parts.update import UpdateStep, linear_lr
from rlpipe.run import worlds
from rlpipe.run.bookkeeping import Bookkeeping
from rlpipe.run.progress import Progress
from rlpipe.scale.collectors import collector


def checkpoint(actor, critic, optim, schedule, progress: Progress, window, frames: int) -> dict:
    """What a policy-gradient checkpoint holds (the resumed run continues from it)."""
    return {
        "actor": actor.state_dict(),
        "critic": critic.state_dict(),
        "optimizer": optim.state_dict(),
        "schedule": schedule.state_dict(),
        "progress": {**progress.state_dict(), "frames": frames},
        "recent_returns": list(window.recent),
    }


def restore(saved: dict, actor, critic, optim, schedule, progress: Progress, window) -> None:
    actor.load_state_dict(saved["actor"])
    critic.load_state_dict(saved["critic"])
    optim.load_state_dict(saved["optimizer"])
    schedule.restore(saved)
    progress.resume_from(saved["progress"])
    window.recent.extend(saved["recent_returns"])


def greedy_policy(cfg, state: dict, env: EnvBase) -> ProbabilisticActor:
    """The policy of a checkpoint, for `rlpipe eval`: its most likely action (categorical) or
    its squashed mean (continuous), a ProbabilisticActor's default outside a collector."""
    actor = policy_actor(cfg.algo, env)
    actor.load_state_dict(state["actor"])
    return actor


@dataclass
class OnPolicyRun:
    """What a policy-gradient loop needs besides its networks and loss."""

    optim: torch.optim.Optimizer
    step: UpdateStep
    """The gradient step (clipping, the non-finite policy, the optimizer step)."""
    schedule: LRScheduler
    """The learning rate over the run's frames, stepped once per collected batch."""
    progress: Progress
    """Counters: frames, episodes, updates (restored on resume)."""
    window: Window
    collector: object
    books: Bookkeeping


def start(session, env, actor, critic, loss, reference=None, lr_end=None) -> OnPolicyRun:
    """Adam over the loss's parameters and its learning rate (from algo.lr to ``lr_end`` over
    the run; None: constant), the counters and statistics (restored from the checkpoint on
    resume), the collector for the frames still to collect, the bookkeeping."""
    cfg = session.cfg
    params = list(loss.parameters())
    optim = torch.optim.Adam(params, lr=cfg.algo.lr)
    schedule = linear_lr(optim, cfg.algo.lr, lr_end, cfg)
    progress = Progress(frames=session.start_frames)
    window = Window(session.solve_at)
    if session.resume_state is not None:
        with session.restoring():
            saved = session.resume_state
            restore(saved, actor, critic, optim, schedule, progress, window)
            worlds.restore_generators(env, saved)
    run_collector = collector(cfg, env, actor, progress)

    def state(frames: int) -> dict:
        return checkpoint(actor, critic, optim, schedule, progress, window, frames)

    books = Bookkeeping(session, actor, window, progress, state, env, reference)
    step = UpdateStep(params, optim, cfg.algo)
    return OnPolicyRun(optim, step, schedule, progress, window, run_collector, books)
