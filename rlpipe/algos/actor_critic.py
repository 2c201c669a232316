"""Actor-critic with GAE: A2C and PPO from TorchRL parts. One loop, top to bottom:

    collect a batch [envs, steps] with the sampling policy -> advantages and value targets by
    GAE(gamma, lambda) under the current critic -> A2C: one gradient step on the batch; PPO:
    ``epochs`` passes over it in random mini-batches (TorchRL's SamplerWithoutReplacement) ->
    evaluate the greedy policy every K frames -> log -> checkpoint

The losses are TorchRL's A2CLoss and ClipPPOLoss (parts.losses.actor_critic_loss); the gradient
step is ``step()``. Unlike REINFORCE the batches need not hold whole episodes: GAE bootstraps
from V at the batch's end and at time limits, and never across a terminal state.
"""

from __future__ import annotations

import torch
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement

from rlpipe.config import ConfigError
from rlpipe.parts import losses, nets
from rlpipe.parts.episodes import Window
from rlpipe.parts.update import UpdateStep, step_schedule
from rlpipe.run import bookkeeping, worlds
from rlpipe.run.session import Algorithm

from . import on_policy

LOGGED = {
    "loss_objective": "loss/policy",
    "loss_critic": "loss/value",
    "loss_entropy": "loss/entropy",
    "entropy": "train/entropy",
    "clip_fraction": "train/clip_fraction",
    "kl_approx": "train/kl_approx",
}
"""TorchRL loss outputs -> rlpipe metric names."""


def step(batch, loss, update: UpdateStep) -> dict[str, torch.Tensor]:
    """One gradient step on the sum of the loss terms (policy, value, entropy)."""
    out = loss(batch)
    total = sum(value for key, value in out.items() if key.startswith("loss_"))
    present = set(out.keys())
    return update(total, {name: out[key] for key, name in LOGGED.items() if key in present})


def minibatch_buffer(algo, frames_per_batch: int) -> ReplayBuffer | None:
    """PPO's mini-batches: each collected batch is stored once and sampled without replacement
    (an epoch is one pass in a random order); A2C needs none."""
    if algo.name != "ppo":
        return None
    return ReplayBuffer(
        storage=LazyTensorStorage(frames_per_batch),
        sampler=SamplerWithoutReplacement(drop_last=True),
        batch_size=algo.minibatch_size,
    )


def update(batch, loss, step_fn: UpdateStep, algo, minibatches, window: Window) -> int:
    """Advantages for the batch, then A2C's one step or PPO's epochs; returns the steps taken."""
    with torch.no_grad():
        loss.value_estimator(batch)
    flat = batch.reshape(-1)
    if minibatches is None:
        out = step(flat, loss, step_fn)
        window.add(out)
        return int(out["train/skipped_batches"] == 0)
    minibatches.empty()
    minibatches.extend(flat)
    steps = 0
    for _ in range(algo.epochs):
        for _ in range(flat.numel() // algo.minibatch_size):
            out = step(minibatches.sample(), loss, step_fn)
            window.add(out)
            steps += int(out["train/skipped_batches"] == 0)
    return steps


def train(session) -> dict:
    cfg, algo = session.cfg, session.cfg.algo
    if algo.name == "ppo" and algo.minibatch_size > cfg.collector.frames_per_batch:
        raise ConfigError(
            "algo.minibatch_size",
            algo.minibatch_size,
            f"at most collector.frames_per_batch ({cfg.collector.frames_per_batch})",
            "is too large",
        )
    env = worlds.training_env(cfg)
    actor = nets.policy_actor(algo, env)
    critic = nets.value_network(algo, env)
    loss = losses.actor_critic_loss(algo, actor, critic)
    run = on_policy.start(session, env, actor, critic, loss, lr_end=0.0 if algo.anneal_lr else None)
    minibatches = minibatch_buffer(algo, cfg.collector.frames_per_batch)
    for batch in run.collector:
        run.progress.frames += batch.numel()
        frames = run.progress.frames
        run.progress.episodes += run.window.add_episodes(batch, frames - batch.numel())
        lr = run.optim.param_groups[0]["lr"]  # the rate this batch trains at
        with bookkeeping.at_frame(frames):
            run.progress.updates += update(batch, loss, run.step, algo, minibatches, run.window)
        step_schedule(run.schedule)
        if run.books.after_batch(frames, {"train/lr": lr}):
            break
    run.collector.shutdown()
    return run.books.finish(run.progress.frames)


ALGORITHM = Algorithm(train=train, policy=on_policy.greedy_policy)
