"""Factories of TorchRL components, built from config and the env's specs.

Q-network (``MLP`` -> ``QValueActor``, optional dueling head), exploration (``EGreedyModule``),
replay (``TensorDictReplayBuffer`` / ``TensorDictPrioritizedReplayBuffer``, optional
``MultiStepTransform``), loss (``DQNLoss`` with its value estimator), target updater
(``SoftUpdate`` / ``HardUpdate``), optimizer and ``Collector``. The training loops in dqn.py and
friends compose these; nothing here learns.
"""

from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.collectors import Collector
from torchrl.data import (
    LazyTensorStorage,
    TensorDictPrioritizedReplayBuffer,
    TensorDictReplayBuffer,
)
from torchrl.data.postprocs import MultiStep
from torchrl.envs import EnvBase
from torchrl.modules import MLP, EGreedyModule, QValueActor
from torchrl.objectives import DQNLoss, HardUpdate, SoftUpdate, ValueEstimators

from rlpipe import segment_tree

ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU, "sigmoid": nn.Sigmoid}
OPTIMIZERS = {
    "adam": torch.optim.Adam,
    "adamw": torch.optim.AdamW,
    "adadelta": torch.optim.Adadelta,
}


class DuelingHead(nn.Module):
    """Q(s, a) = V(s) + A(s, a) - mean_a A(s, a) over a shared MLP trunk (Wang et al. 2016)."""

    def __init__(self, obs_dim: int, n_actions: int, hidden: list[int], activation: type):
        super().__init__()
        self.trunk = MLP(
            in_features=obs_dim,
            out_features=hidden[-1],
            num_cells=hidden[:-1],
            activation_class=activation,
            activate_last_layer=True,
        )
        self.value = nn.Linear(hidden[-1], 1)
        self.advantage = nn.Linear(hidden[-1], n_actions)

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        features = self.trunk(observation)
        advantage = self.advantage(features)
        return self.value(features) + advantage - advantage.mean(dim=-1, keepdim=True)


def observation_dim(env: EnvBase) -> int:
    spec = env.observation_spec["observation"]
    return int(spec.shape[-1]) if spec.shape[len(env.batch_size) :] else 1


def n_actions(env: EnvBase) -> int:
    return int(env.action_spec_unbatched.space.n)


def q_actor(algo, env: EnvBase) -> QValueActor:
    """A QValueActor over an MLP giving Q(s, a) for every action in one forward pass."""
    obs_dim, actions = observation_dim(env), n_actions(env)
    activation = ACTIVATIONS[algo.activation]
    if algo.dueling:
        net = DuelingHead(obs_dim, actions, list(algo.hidden), activation)
    else:
        net = MLP(
            in_features=obs_dim,
            out_features=actions,
            num_cells=list(algo.hidden),
            activation_class=activation,
        )
    return QValueActor(
        net, in_keys=["observation"], spec=env.action_spec_unbatched, action_space="categorical"
    )


def exploration(algo, env: EnvBase) -> EGreedyModule:
    """Epsilon-greedy over the actor's action; linear annealing steps with frames collected."""
    return EGreedyModule(
        env.action_spec_unbatched,
        eps_init=algo.epsilon_start,
        eps_end=algo.epsilon_end,
        annealing_num_steps=algo.epsilon_anneal_frames,
    )


def replay_buffer(algo, total_frames: int) -> TensorDictReplayBuffer:
    """Uniform or prioritized replay of the most recent ``buffer_size`` transitions."""
    storage = LazyTensorStorage(max_size=algo.buffer_size)
    kwargs = {"storage": storage, "batch_size": algo.batch_size}
    if algo.prioritized:
        if segment_tree.TORCHRL_TREES:
            return TensorDictPrioritizedReplayBuffer(
                alpha=algo.alpha, beta=algo.beta_start, priority_key="td_error", **kwargs
            )
        sampler = segment_tree.NumpyPrioritizedSampler(
            max_capacity=algo.buffer_size, alpha=algo.alpha, beta=algo.beta_start
        )
        return TensorDictReplayBuffer(sampler=sampler, priority_key="td_error", **kwargs)
    return TensorDictReplayBuffer(**kwargs)


def dqn_loss(algo, actor: QValueActor) -> DQNLoss:
    loss = DQNLoss(
        actor,
        loss_function="smooth_l1" if algo.loss == "huber" else "l2",
        delay_value=True,
        double_dqn=algo.double_dqn,
        action_space="categorical",
    )
    loss.make_value_estimator(ValueEstimators.TD0, gamma=algo.gamma)
    return loss


def loss_value(loss: DQNLoss, compile: bool = False):
    """The loss as a function of a mini-batch, optionally compiled (torch.compile: measured
    2.6x faster DQN updates on 2 CPU cores for a 256-256 MLP, batch 128)."""

    def value(batch):
        return loss(batch)["loss"]

    return torch.compile(value) if compile else value


def target_updater(algo, loss: DQNLoss):
    if algo.target_update == "soft":
        return SoftUpdate(loss, tau=algo.tau)
    return HardUpdate(loss, value_network_update_interval=algo.hard_update_period)


def optimizer(algo, loss: DQNLoss) -> torch.optim.Optimizer:
    kwargs = {"lr": algo.lr}
    if algo.optimizer != "adam":
        kwargs["weight_decay"] = algo.weight_decay
    return OPTIMIZERS[algo.optimizer](loss.parameters(), **kwargs)


class NStepReturns(nn.Module):
    """n-step returns of a collected batch: TorchRL's ``MultiStep`` postproc, plus the done
    flags of each window's last step.

    ``MultiStep`` sums the discounted rewards and moves ``("next", "observation")`` n steps on,
    but leaves ``("next", "terminated")`` at step t's own value, so a window that runs into a
    terminal state would bootstrap from the value of the terminal observation
    (tests/test_dqn.py shows it). Windows are cut at episode ends and at the batch's end
    (``steps_to_next_obs`` then is < n and the value estimator discounts by gamma^steps).
    """

    def __init__(self, gamma: float, n_steps: int):
        super().__init__()
        self.multi_step = MultiStep(gamma=gamma, n_steps=n_steps)

    def forward(self, batch):
        out = self.multi_step(batch)
        steps = out["steps_to_next_obs"].reshape(batch.shape)
        time = batch.ndim - 1
        shape = [1] * time + [batch.shape[-1]]
        last = torch.arange(batch.shape[-1]).reshape(shape) + steps - 1
        for key in ("done", "terminated", "truncated"):
            flag = batch["next", key]
            index = last.reshape(*last.shape, *([1] * (flag.ndim - batch.ndim)))
            out["next", key] = flag.gather(time, index.expand_as(flag))
        return out


IN_PROCESS_COLLECTOR_OPTIONS = {"track_traj_ids": False}
"""Options of the Collector in the learner's process: no ("collector", "traj_ids") (nothing in
rlpipe splits or samples by trajectory, and updating them costs a pass over the batch's done
flags every step; bench.bench_lander_env measures the Collector with these options)."""


def collector(
    cfg, env: EnvBase, policy: TensorDictModule | TensorDictSequential, start_frames: int
) -> Collector:
    """A Collector for the frames still to collect (a resumed run continues the count): in this
    process on ``env`` (collector.workers=1, backend local), else on K workers' own envs
    (distributed.collector: local processes or Ray actors)."""
    c, algo = cfg.collector, cfg.algo
    remaining = max(c.total_frames - start_frames, c.frames_per_batch)
    init_random_frames = max(c.init_random_frames - start_frames, 0)
    n_step = getattr(algo, "n_step", 1)  # n-step returns: DQN's; on-policy loops have none
    postproc = NStepReturns(algo.gamma, n_step) if n_step > 1 else None
    if c.remote:
        from rlpipe import distributed

        return distributed.collector(cfg, policy, remaining, init_random_frames, postproc)
    return Collector(
        env,
        policy,
        frames_per_batch=c.frames_per_batch,
        total_frames=remaining,
        init_random_frames=init_random_frames,
        postproc=postproc,
        auto_register_policy_transforms=False,
        **IN_PROCESS_COLLECTOR_OPTIONS,
    )
