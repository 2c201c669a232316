"""Losses, their value estimators, target updaters and optimizers: ``DQNLoss`` (TD(0) on
n-step windows, double DQN, Huber or L2) with ``SoftUpdate`` / ``HardUpdate``; PQN's Q(lambda)
target (TorchRL's ``TDLambdaEstimator`` over max_a Q) and its ``QLambdaLoss``; ``ReinforceLoss``,
``A2CLoss`` and ``ClipPPOLoss`` with TorchRL's ``GAE`` estimator."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase, is_tensor_collection
from torch import nn
from torchrl.modules import ProbabilisticActor, QValueActor, ValueOperator
from torchrl.objectives import (
    A2CLoss,
    ClipPPOLoss,
    DQNLoss,
    HardUpdate,
    LossModule,
    ReinforceLoss,
    SoftUpdate,
    ValueEstimators,
)
from torchrl.objectives.value import TDLambdaEstimator

OPTIMIZERS = {
    "adam": torch.optim.Adam,
    "adamw": torch.optim.AdamW,
    "adadelta": torch.optim.Adadelta,
    "radam": torch.optim.RAdam,
}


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


class ForeachSoftUpdate(SoftUpdate):
    """TorchRL's SoftUpdate, its step one foreach lerp over all the parameters. TorchRL's own
    walks its tensordicts parameter by parameter, which cost about a sixth of lander_dqn's
    whole update (bench/results.md, learner); the arithmetic is the same:
    W_target <- W_target + tau (W - W_target)."""

    _pairs: tuple[list[torch.Tensor], list[torch.Tensor]] | None = None

    def step(self) -> None:
        if self._pairs is None:  # the leaves TorchRL's step would walk, in the same pairs
            sources, targets = [], []
            for key, source in self._sources.items():
                target = self._targets.get(f"target_{key}")
                if isinstance(source, torch.Tensor) and not is_tensor_collection(source):
                    sources.append(source.data)
                    targets.append(target.data)
                    continue
                for leaf, value in source.items(True, True):
                    sources.append(value.data)
                    targets.append(target.get(leaf).data)
            self._pairs = (targets, sources)
        torch._foreach_lerp_(*self._pairs, 1 - self.eps)


def target_updater(algo, loss: DQNLoss):
    if algo.target_update == "soft":
        return ForeachSoftUpdate(loss, tau=algo.tau)
    return HardUpdate(loss, value_network_update_interval=algo.hard_update_period)


def optimizer(algo, loss: nn.Module) -> torch.optim.Optimizer:
    """Adam (fused: one kernel for every parameter, measured faster on this CPU than the
    default per-parameter loop), AdamW (fused), Adadelta or RAdam (foreach); the configs with
    ``weight_decay`` (DQN's) set it for all but Adam."""
    kwargs = {"lr": algo.lr}
    if algo.optimizer != "adam" and hasattr(algo, "weight_decay"):
        kwargs["weight_decay"] = algo.weight_decay
    if algo.optimizer in ("adam", "adamw") and hasattr(algo, "adam_eps"):
        kwargs["eps"] = algo.adam_eps
    kwargs["fused" if algo.optimizer in ("adam", "adamw") else "foreach"] = True
    return OPTIMIZERS[algo.optimizer](loss.parameters(), **kwargs)


def q_lambda_estimator(algo, actor: QValueActor) -> TDLambdaEstimator:
    """PQN's target, TorchRL's TD(lambda) estimator over the greedy value
    max_a Q(s', a) (the QValueActor's ``chosen_action_value``) on a rollout [worlds, time]:

        G_t = r_t + gamma [(1 - lambda) max_a Q(s_t+1, a) + lambda G_t+1]

    where an episode's end cuts the trace: at a termination G_t = r_t, at a time limit
    G_t = r_t + gamma max_a Q(s_t+1, a) on the episode's true last observation (the
    collector's ("next", "observation")), and at the rollout's end the same bootstrap.
    ``vectorized=False``: TorchRL's plain backward loop, exact (its vectorized form drops the
    terms below (gamma lambda)^k < 1e-7); tests/test_pqn.py checks it against a loop of its
    own."""
    estimator = TDLambdaEstimator(
        gamma=algo.gamma, lmbda=algo.q_lambda, value_network=actor, vectorized=False
    )
    estimator.set_keys(value="chosen_action_value")
    return estimator


class QLambdaLoss(nn.Module):
    """0.5 (Q(s, a) - G)^2 over a mini-batch, G the Q(lambda) target written into the batch's
    ``value_target`` once per rollout (q_lambda_estimator). Not TorchRL's DQNLoss: with a
    TD(lambda) estimator it recomputes the target from the batch it is given at every call,
    which needs the rollout's time axis, and PQN's epochs take shuffled mini-batches of it
    against a target held fixed over the epochs (docs/design.md, PQN)."""

    def __init__(self, actor: QValueActor):
        super().__init__()
        # the actor's network itself (its first module's): the greedy step after it and the
        # tensordicts around it cost about a sixth of an update, and no loss term needs them
        self.q_network = actor.module[0].module

    def forward(self, batch: TensorDictBase) -> torch.Tensor:
        q = self.q_network(batch["observation"])
        taken = q.gather(-1, batch["action"].long().reshape(-1, 1)).squeeze(-1)
        return 0.5 * (taken - batch["value_target"].reshape(-1)).pow(2).mean()


def reinforce_loss(algo, actor: ProbabilisticActor, critic: ValueOperator) -> ReinforceLoss:
    """-mean_t (A_t log pi(a_t | s_t)) with A_t = G_t - b(s_t).

    GAE with lambda = 1 is the Monte Carlo advantage: sum_k gamma^k r_{t+k} - V(s_t) within the
    episode (TorchRL's TD(1) estimator gives the same numbers but cannot standardize them;
    GAE's ``average_gae`` does). Its value target is G_t, what the baseline is fitted to.
    """
    loss = ReinforceLoss(actor, critic, loss_critic_type="smooth_l1")
    loss.make_value_estimator(
        ValueEstimators.GAE, gamma=algo.gamma, lmbda=1.0, average_gae=algo.normalize
    )
    return loss


def actor_critic_loss(algo, actor: ProbabilisticActor, critic: ValueOperator) -> LossModule:
    """A2CLoss or ClipPPOLoss with entropy bonus and value loss, advantages from GAE(lambda).

    A2C standardizes the advantages of the whole batch (GAE's ``average_gae``: its one gradient
    step sees the whole batch); PPO those of each mini-batch (the loss's
    ``normalize_advantage``, as in the PPO papers' code)."""
    common = {
        "entropy_bonus": algo.entropy_coeff > 0,
        "entropy_coeff": algo.entropy_coeff,
        "critic_coeff": algo.critic_coeff,
        "loss_critic_type": algo.critic_loss,
    }
    if algo.name == "ppo":
        loss = ClipPPOLoss(
            actor,
            critic,
            clip_epsilon=algo.clip_epsilon,
            normalize_advantage=algo.normalize_advantage,
            **common,
        )
        average = False
    else:
        loss = A2CLoss(actor, critic, **common)
        average = algo.normalize_advantage
    loss.make_value_estimator(
        ValueEstimators.GAE, gamma=algo.gamma, lmbda=algo.gae_lambda, average_gae=average
    )
    return loss
