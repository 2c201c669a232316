"""Parallel Q-learning (PQN; Gallici et al., "Simplifying Deep Temporal Difference Learning",
ICLR 2025), composed from TorchRL parts (rlpipe.parts). One loop, top to bottom:

    collect a rollout [worlds, time] with epsilon-greedy worlds -> Q(lambda) targets over it
    under the current network (max bootstrap) -> ``epochs`` passes over it in shuffled
    mini-batches (``dqn.update``: loss, clipping, the non-finite policy, optimizer step) ->
    step epsilon and the learning rate -> evaluate the greedy policy every K frames -> log ->
    checkpoint

No replay buffer (each rollout is trained on, then dropped) and no target network (LayerNorm
after each hidden layer keeps the bootstrap from running away, the paper's point). The target
is TorchRL's TD(lambda) estimator over max_a Q (parts.losses.q_lambda_estimator), the loss
rlpipe's own (parts.losses.QLambdaLoss; why not DQNLoss: docs/design.md).
"""

from __future__ import annotations

import torch
from tensordict.nn import TensorDictSequential
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from rlpipe.config import ConfigError
from rlpipe.parts import exploration, losses, nets
from rlpipe.parts.episodes import Window
from rlpipe.parts.update import UpdateStep, linear_lr, step_schedule
from rlpipe.run import bookkeeping, worlds
from rlpipe.run.session import Algorithm
from rlpipe.scale import collectors

from . import dqn

SPREAD = 7.0
"""epsilon_per_world: world i of N explores at epsilon ** (1 + SPREAD i / (N - 1)) (Ape-X)."""


def epsilon_at(algo, frames: int) -> float:
    """The exploration rate after ``frames`` collected frames (linear, then flat)."""
    if frames >= algo.epsilon_anneal_frames:
        return algo.epsilon_end
    fraction = frames / algo.epsilon_anneal_frames
    return algo.epsilon_start + fraction * (algo.epsilon_end - algo.epsilon_start)


def world_epsilons(algo, epsilon: float, n_worlds: int) -> torch.Tensor:
    """Each world's exploration rate: all ``epsilon``, or Ape-X's spread below it."""
    if not algo.epsilon_per_world or n_worlds == 1:
        return torch.full((n_worlds,), epsilon)
    exponents = 1.0 + SPREAD * torch.arange(n_worlds) / (n_worlds - 1)
    return torch.full((n_worlds,), epsilon).pow(exponents)


def q_lambda_targets(estimator, rollout):
    """The rollout [worlds, time] with its Q(lambda) targets in ``value_target``, flattened to
    the transitions the mini-batches draw from."""
    with torch.no_grad():
        target = estimator.value_estimate(rollout.select("observation", "next"))
    flat = rollout.select("observation", "action").clone(False)
    flat.set("value_target", target)
    return flat.reshape(-1)


def epochs(flat, algo, loss_fn, step: UpdateStep, window, after_step=None) -> int:
    """``algo.epochs`` passes over the rollout's transitions in shuffled mini-batches (a last
    partial one dropped), ``after_step()`` after each applied step; returns the gradient steps
    applied."""
    size = algo.minibatch_size
    steps, per_epoch = 0, flat.numel() // size
    for _ in range(algo.epochs):
        # one gather per epoch; the mini-batches are slices of it (views, no copy each)
        shuffled = flat[torch.randperm(flat.numel())]
        for k in range(per_epoch):
            out = dqn.update(shuffled[k * size : (k + 1) * size], loss_fn, step)
            window.add(out)
            applied = int(out["train/skipped_batches"] == 0)
            if applied and after_step is not None:
                after_step()
            steps += applied
    return steps


def averaged(algo, actor) -> AveragedModel | None:
    """algo.policy_average: the moving average of ``actor``'s weights (its ``module`` is the
    greedy policy), or None."""
    if algo.policy_average is None:
        return None
    return AveragedModel(actor, multi_avg_fn=get_ema_multi_avg_fn(algo.policy_average))


def train(session) -> dict:
    cfg, algo = session.cfg, session.cfg.algo
    _check(cfg)
    env = worlds.training_env(cfg)
    actor = nets.q_actor(algo, env)
    explore = exploration.egreedy(algo, env)
    estimator = losses.q_lambda_estimator(algo, actor)
    loss = losses.QLambdaLoss(actor)
    optim = losses.optimizer(algo, loss)
    step = UpdateStep(actor.parameters(), optim, algo)
    schedule = linear_lr(optim, algo.lr, algo.lr_end, cfg)
    average = averaged(algo, actor)
    after_step = None if average is None else (lambda: average.update_parameters(actor))
    greedy = actor if average is None else average.module
    # epsilon follows from the frames: no module of its own; "actor" is the greedy policy
    modules = {"actor": greedy, "optimizer": optim, "schedule": schedule}
    if average is not None:
        modules |= {"online": actor, "average": average}
    session.checkpointed({**modules, "env_generators": worlds.Generators(env)})
    progress = session.state.progress
    window = Window(session.solve_at, session.state)
    explore.eps = world_epsilons(algo, epsilon_at(algo, progress.frames), cfg.env.num_envs)
    collector = collectors.collector(cfg, env, TensorDictSequential(actor, explore), progress)
    books = bookkeeping.Bookkeeping(session, greedy, window)
    for rollout in collector:
        progress.frames += rollout.numel()
        frames = progress.frames
        progress.episodes += window.add_episodes(rollout, frames - rollout.numel())
        flat = q_lambda_targets(estimator, rollout)
        with bookkeeping.at_frame(frames):
            progress.updates += epochs(flat, algo, loss, step, window, after_step)
        lr = optim.param_groups[0]["lr"]  # the rate this rollout trained at
        step_schedule(schedule)
        epsilon = epsilon_at(algo, frames)
        explore.eps.copy_(world_epsilons(algo, epsilon, cfg.env.num_envs))
        metrics = {"train/epsilon": epsilon, "train/lr": lr}
        if books.after_batch(frames, metrics):
            break
    collector.shutdown()
    return books.finish(progress.frames)


def _check(cfg) -> None:
    """Whole rollouts of every world, and at least one mini-batch in each."""
    c, algo = cfg.collector, cfg.algo
    if c.frames_per_batch % cfg.env.num_envs:
        raise ConfigError(
            "collector.frames_per_batch",
            c.frames_per_batch,
            f"a multiple of env.num_envs ({cfg.env.num_envs}) for algo pqn (a rollout of the "
            "same length in every world)",
            "does not split evenly",
        )
    if algo.minibatch_size > c.frames_per_batch:
        raise ConfigError(
            "algo.minibatch_size",
            algo.minibatch_size,
            f"at most collector.frames_per_batch ({c.frames_per_batch})",
            "is too large",
        )


ALGORITHM = Algorithm(train=train, policy=dqn.greedy_policy, discrete_actions=True)
__all__ = ["ALGORITHM", "epsilon_at", "q_lambda_targets", "train", "world_epsilons"]
