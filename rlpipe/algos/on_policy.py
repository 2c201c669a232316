"""What the two on-policy families (REINFORCE, A2C/PPO) share around their loops: the optimizer,
the modules a checkpoint holds, the collector, the bookkeeping, and the policy of a checkpoint.
The learning stays in each family's loop."""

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


def greedy_policy(cfg, modules: dict, env: EnvBase) -> ProbabilisticActor:
    """The policy of a checkpoint's modules, for `rlpipe eval`: its most likely action
    (categorical) or its squashed mean (continuous), a ProbabilisticActor's default outside a
    collector."""
    actor = policy_actor(cfg.algo, env)
    actor.load_state_dict(modules["actor"])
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
    """The run state's counters: frames, episodes, updates."""
    window: Window
    collector: object
    books: Bookkeeping


def start(session, env, actor, critic, loss, reference=None, lr_end=None) -> OnPolicyRun:
    """Adam over the loss's parameters and its learning rate (from algo.lr to ``lr_end`` over
    the run; None: constant), what a checkpoint holds (restored from it on resume), the
    collector for the frames still to collect, the bookkeeping."""
    cfg = session.cfg
    params = list(loss.parameters())
    optim = torch.optim.Adam(params, lr=cfg.algo.lr)
    schedule = linear_lr(optim, cfg.algo.lr, lr_end, cfg)
    modules = {"actor": actor, "critic": critic, "optimizer": optim, "schedule": schedule}
    session.checkpointed({**modules, "env_generators": worlds.Generators(env)})
    progress = session.state.progress
    window = Window(session.solve_at, session.state)
    run_collector = collector(cfg, env, actor, progress)
    books = Bookkeeping(session, actor, window, reference)
    step = UpdateStep(params, optim, cfg.algo)
    return OnPolicyRun(optim, step, schedule, progress, window, run_collector, books)
