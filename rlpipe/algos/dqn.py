"""Deep Q-learning, composed from TorchRL parts (rlpipe.parts). One loop, top to bottom:

    collect a batch -> extend the replay buffer -> gradient updates (each followed by a
    target-network update) -> step epsilon -> evaluate the greedy policy every K frames ->
    log -> checkpoint

The gradient step is ``update()``, inside ``Learner.step`` (with the priorities and the target
network). ``algo.train_on=episode_end`` swaps the replay buffer for the
student paper's scheme (each finished episode trained on once, newest transition first).
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictSequential

from rlpipe.parts import exploration, losses, nets, replay
from rlpipe.parts.episodes import EpisodeStacks, Window
from rlpipe.parts.update import UpdateStep, linear_lr, step_schedule
from rlpipe.run import bookkeeping, worlds
from rlpipe.run.bookkeeping import NonFiniteError
from rlpipe.run.session import Algorithm
from rlpipe.scale import collectors
from rlpipe.tabular import value_iteration


def update(batch, loss_fn, step: UpdateStep) -> dict[str, torch.Tensor]:
    """One gradient step on a mini-batch (the loss writes the new TD errors into ``batch``);
    a non-finite loss or gradient norm is never applied (parts.update.UpdateStep)."""
    value = loss_fn(batch)
    return step(value, {"loss/td": value})


class Learner:
    """DQN's gradient side, built from the config: the loss (compiled with algo.compile), the
    optimizer, the target updater and, with prioritized replay, the priorities. ``step`` is one
    whole update on a sampled mini-batch (bench.learner measures it against a bare PyTorch
    loop)."""

    def __init__(self, algo, actor, replay_buffer):
        self.algo, self.replay_buffer = algo, replay_buffer
        self.loss = losses.dqn_loss(algo, actor)
        self.loss_fn = losses.loss_value(self.loss, compile=algo.compile)
        self.target = losses.target_updater(algo, self.loss)
        self.optim = losses.optimizer(algo, self.loss)
        self.update = UpdateStep(
            self.loss.value_network_params.values(True, True), self.optim, algo
        )

    def step(self, sample) -> dict[str, torch.Tensor]:
        """update(), then the sample's new priorities and the target network's step (neither
        when a non-finite batch was skipped)."""
        out = update(sample, self.loss_fn, self.update)
        if out["train/skipped_batches"] > 0:
            return out
        if self.algo.prioritized:
            replay.update_priorities(self.replay_buffer, sample)
        self.target.step()
        return out


def train(session) -> dict:
    cfg, algo = session.cfg, session.cfg.algo
    env = worlds.training_env(cfg)
    device = worlds.learner_device(cfg)  # the learner's; the worlds step on the CPU
    actor = nets.q_actor(algo, env).to(device)
    explore = exploration.egreedy(algo, env).to(device)
    replay_buffer = replay.replay_buffer(algo, cfg.collector.total_frames, device=device)
    learner = Learner(algo, actor, replay_buffer)
    loss, optim = learner.loss, learner.optim
    schedule = linear_lr(optim, algo.lr, algo.lr_end, cfg)
    stacks = EpisodeStacks() if algo.train_on == "episode_end" else None
    modules = {
        "actor": actor,
        "loss": loss,
        "optimizer": optim,
        "schedule": schedule,
        "exploration": exploration.Epsilon(explore),
    }
    if cfg.checkpoint.replay_buffer:
        modules["replay"] = replay_buffer
    if not cfg.collector.remote:  # workers in other processes keep their own generators
        modules["env_generators"] = worlds.Generators(env)
    # (a checkpoint saved without the replay buffer, or by workers, leaves those fresh)
    session.checkpointed(modules, optional=("replay", "env_generators"))
    progress = session.state.progress
    window = Window(session.solve_at, session.state)
    # n-step returns on the learner's side, after the episodes are counted from the batch's
    # own done flags (the windows' flags mark an episode's end up to n times).
    n_step = replay.NStepReturns(algo.gamma, algo.n_step) if algo.n_step > 1 else None
    policy = TensorDictSequential(actor, explore)
    collector = collectors.collector(cfg, env, policy, progress, device)
    weights = collectors.WeightSync(cfg.collector, collector, policy)
    books = bookkeeping.Bookkeeping(session, worlds.OnDevice(actor, device), window)

    def step(sample) -> None:
        with bookkeeping.at_frame(progress.frames):
            out = learner.step(sample)
        window.add(out)
        progress.updates += int(out["train/skipped_batches"] == 0)

    for batch in collector:
        progress.frames += batch.numel()
        frames = progress.frames
        progress.episodes += window.add_episodes(batch, frames - batch.numel())
        learning = frames > cfg.collector.init_random_frames
        if stacks is not None:
            for episode in stacks.push(batch):
                episode = n_step(episode.unsqueeze(0)).squeeze(0) if n_step else episode
                if learning:
                    for start in range(episode.shape[0], 0, -algo.batch_size):
                        step(episode[max(start - algo.batch_size, 0) : start])
        else:
            replay_buffer.extend(replay.transitions(n_step(batch) if n_step else batch))
            if learning and len(replay_buffer) >= algo.batch_size:
                progress.debt += algo.updates_per_batch
                while progress.debt >= 1.0:
                    progress.debt -= 1.0
                    step(replay_buffer.sample())
        _step_exploration(algo, explore, replay_buffer, batch.numel(), frames, cfg, progress)
        lr = optim.param_groups[0]["lr"]  # the rate this batch trained at
        step_schedule(schedule)
        weights.after_batch()  # workers > 1 or Ray: the learner's weights every K batches
        metrics = {"train/epsilon": explore.eps.item(), "train/lr": lr}
        if weights.every is not None:
            metrics["train/weight_pushes"] = weights.pushes
        if books.after_batch(frames, metrics):
            break
    collector.shutdown()
    frames = progress.frames
    q_table = finite_q_table(cfg, actor) if cfg.env.name in worlds.FINITE_ENVS else {}
    return books.finish(frames, q_table)


def greedy_policy(cfg, modules, env):
    """The greedy Q-network of a checkpoint's modules, for `rlpipe eval`."""
    actor = nets.q_actor(cfg.algo, env)
    actor.load_state_dict(modules["actor"])
    return actor


def _step_exploration(algo, explore, replay_buffer, batch_frames, frames, cfg, progress) -> None:
    if algo.epsilon_schedule == "linear":
        explore.step(batch_frames)
    else:  # the lecture lab's per-episode decay
        eps = max(algo.epsilon_end, algo.epsilon_start * algo.epsilon_decay**progress.episodes)
        explore.eps.fill_(eps)
    if algo.prioritized:  # importance-sampling exponent annealed to 1 over the run
        fraction = min(frames / cfg.collector.total_frames, 1.0)
        replay_buffer.sampler.beta = algo.beta_start + fraction * (1.0 - algo.beta_start)


def finite_q_table(cfg, actor) -> dict:
    """Q(s, a) of every state of a finite world read off the network (one-hot inputs), and its
    distance to the dynamic-programming table."""
    mdp = worlds.finite_world(cfg.env)
    n = mdp.n_states
    obs = torch.eye(n) if cfg.env.observation == "one_hot" else torch.arange(n)
    with torch.no_grad():
        q = actor(TensorDict({"observation": obs}, [n]))["action_value"].double().numpy()
    q_star = value_iteration(mdp, cfg.algo.gamma).Q
    error = float(np.abs(q - q_star).max() / np.abs(q_star).max())
    return {
        "result/Q": q.tolist(),
        "reference/Q": q_star.tolist(),
        "eval/q_relative_error": error,
        "eval/policy_optimal": float(
            np.all(q_star[np.arange(n), q.argmax(1)] >= q_star.max(1) - 1e-9)
        ),
    }


ALGORITHM = Algorithm(
    train=train,
    policy=greedy_policy,
    discrete_actions=True,
    remote_collection=True,
    any_device=True,
)
__all__ = ["ALGORITHM", "NonFiniteError", "train", "update"]
