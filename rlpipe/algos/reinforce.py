"""REINFORCE (Williams 1992), the lecture's policy gradient, from TorchRL parts. One loop:

    collect frames with the sampling policy -> hand over the episodes that ended
    (parts.episodes.EpisodeStacks) -> once ``episodes_per_update`` whole episodes are in, one
    gradient step on -mean_t A_t log pi(a_t | s_t) -> evaluate the greedy policy every K
    frames -> log -> checkpoint

A_t is the discounted reward-to-go G_t minus a baseline (0, or a learned V(s_t)), standardized
over the update's episodes (parts.losses.reinforce_loss: TorchRL's ReinforceLoss with GAE at
lambda = 1). The gradient step is ``update()``. An episode still running when an update happens
keeps its earlier steps (taken by the previous policy): the collector's batches are short so
that little of an episode is that stale.

On a finite world (and on the discrete MuJoCo walker, through its estimated 16-state model) the
run also measures policy iteration's policy on the same evaluation episodes
(``reference/policy_iteration_return``); ``eval.goal_fraction`` makes the goal a fraction of it.
"""

from __future__ import annotations

import torch

from rlpipe.parts import losses, nets
from rlpipe.parts.episodes import EpisodeStacks
from rlpipe.parts.update import UpdateStep, step_schedule
from rlpipe.run import bookkeeping, worlds
from rlpipe.run.evaluate import run_episodes
from rlpipe.run.progress import RECENT_EPISODES
from rlpipe.run.session import Algorithm
from rlpipe.tabular import policy_iteration
from rlpipe.tabular.runs import TablePolicy

from . import on_policy

REFERENCE_KEY = "reference/policy_iteration_return"


def entropy_coeff_at(algo, frames: int, total_frames: int) -> float:
    """The entropy bonus's weight after ``frames`` frames (algo.entropy_coeff_end: linear)."""
    if algo.entropy_coeff_end is None:
        return algo.entropy_coeff
    fraction = min(frames / total_frames, 1.0)
    return algo.entropy_coeff + fraction * (algo.entropy_coeff_end - algo.entropy_coeff)


def update(episodes, loss, step: UpdateStep, algo, entropy_coeff=None) -> dict[str, torch.Tensor]:
    """One gradient step on whole episodes (concatenated in time, ends marked by done), with
    the entropy bonus weighted ``entropy_coeff`` (default: algo.entropy_coeff)."""
    coeff = algo.entropy_coeff if entropy_coeff is None else entropy_coeff
    out = loss(episodes)  # writes advantage (standardized G_t - b) and value_target (G_t)
    entropy = loss.actor_network.get_dist(episodes).entropy().mean()
    total = out["loss_actor"] - coeff * entropy
    terms = {"loss/policy": out["loss_actor"]}
    if algo.baseline:
        total = total + algo.critic_coeff * out["loss_value"]
        terms["loss/value"] = out["loss_value"]
    if coeff:
        terms["loss/entropy"] = -coeff * entropy
    metrics = step(total, terms)
    if metrics["train/skipped_batches"] > 0:
        return metrics
    return {
        **metrics,
        "train/entropy": entropy.detach(),
        "train/reward_to_go": episodes["value_target"].mean(),
    }


def train(session) -> dict:
    cfg, algo = session.cfg, session.cfg.algo
    env = worlds.training_env(cfg)
    reference = _reference(session)
    actor = nets.policy_actor(algo, env)
    critic = nets.value_network(algo, env) if algo.baseline else nets.zero_value(env)
    loss = losses.reinforce_loss(algo, actor, critic)
    run = on_policy.start(session, env, actor, critic, loss, reference)
    progress, window = run.progress, run.window
    stacks, finished = EpisodeStacks(), []
    for batch in run.collector:
        progress.frames += batch.numel()
        frames = progress.frames
        progress.episodes += window.add_episodes(batch, frames - batch.numel())
        finished += stacks.push(batch)
        if len(finished) >= algo.episodes_per_update:
            coeff = entropy_coeff_at(algo, frames, cfg.collector.total_frames)
            with bookkeeping.at_frame(frames):
                out = update(torch.cat(finished), loss, run.step, algo, coeff)
            window.add(out)
            if algo.entropy_coeff_end is not None:
                window.add({"train/entropy_coeff": coeff})
            progress.updates += int(out["train/skipped_batches"] == 0)
            finished = []
        lr = run.optim.param_groups[0]["lr"]
        step_schedule(run.schedule)
        if run.books.after_batch(frames, {"train/lr": lr}):
            break
    run.collector.shutdown()
    recent = list(session.state.recent)
    full = len(recent) == RECENT_EPISODES
    return run.books.finish(
        progress.frames, {"train/return_last_100": sum(recent) / len(recent)} if full else {}
    )


def _reference(session) -> dict[str, float]:
    """Policy iteration's policy (at the learner's gamma) played on the evaluation episodes;
    with eval.goal_fraction, the goal becomes that fraction of its mean return. On the discrete
    walker, policy iteration solves the 16-state model estimated from its rollouts (the one
    experiment=walker_mujoco_policy_iteration solves for the same seed and env)."""
    cfg = session.cfg
    if cfg.env.name in worlds.FINITE_ENVS:
        mdp = worlds.finite_world(cfg.env)
    elif cfg.env.name in worlds.MODEL_ENVS and not cfg.env.continuous:
        mdp, _ = worlds.estimated_world(cfg)
    else:
        return {}  # algos.registry.check_compatible refuses eval.goal_fraction here
    policy = policy_iteration(mdp, cfg.algo.gamma).policy
    env = worlds.episodes_env(cfg, "validation", cfg.eval.episodes)  # the validation episodes
    returns = run_episodes(env, TablePolicy(policy), cfg.eval.episodes)
    value = returns.summary()["eval/mean_return"]
    if cfg.eval.goal_fraction is not None:
        session.state.goal_return = cfg.eval.goal_fraction * value
    return {REFERENCE_KEY: value}


ALGORITHM = Algorithm(train=train, policy=on_policy.greedy_policy, relative_goal=True)
