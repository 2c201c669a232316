"""Factories of the policy-gradient families' TorchRL components, built from config and the env's
specs.

Policy: a ``ProbabilisticActor`` over an MLP, a ``Categorical`` over discrete actions (softmax of
the logits) or, for bounded continuous actions, a ``TanhNormal`` with a state-independent scale
(``AddStateIndependentNormalScale``). Value network: a ``ValueOperator`` over an MLP; REINFORCE
without a baseline gets ``ZeroValue`` instead, so that one code path (TorchRL's ``GAE`` value
estimator with lambda = 1) gives the reward-to-go G_t with or without a baseline. Losses:
``ReinforceLoss``, ``A2CLoss``, ``ClipPPOLoss``, each with its ``GAE`` estimator.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict.nn import AddStateIndependentNormalScale, TensorDictModule
from torch import nn
from torchrl.envs import EnvBase
from torchrl.modules import MLP, ProbabilisticActor, TanhNormal, ValueOperator
from torchrl.objectives import A2CLoss, ClipPPOLoss, LossModule, ReinforceLoss, ValueEstimators

from rlpipe import components, loop
from rlpipe.components import ACTIVATIONS, observation_dim
from rlpipe.dqn_parts import Window


class StateIndex(nn.Module):
    """The lecture's "single valued array" input: a state index 0..n-1 as one float in [0, 1]."""

    def __init__(self, n_states: int):
        super().__init__()
        self.scale = 1.0 / max(n_states - 1, 1)

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return observation.unsqueeze(-1).float() * self.scale


class ZeroValue(nn.Module):
    """V(s) = 0: REINFORCE without a baseline (the advantage is G_t itself). No parameters."""

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return observation.new_zeros((*observation.shape[:-1], 1), dtype=torch.float32)


def _inputs(env: EnvBase) -> nn.Module:
    """The observation as a float feature vector: an index observation (finite worlds) becomes
    one float, anything else passes as it is."""
    spec = env.observation_spec["observation"]
    if spec.dtype in (torch.int64, torch.int32):
        return StateIndex(int(spec.space.n))
    return nn.Identity()


def _mlp(env: EnvBase, out_features: int, hidden: list[int], activation: str) -> nn.Module:
    net = MLP(
        in_features=observation_dim(env),
        out_features=out_features,
        num_cells=list(hidden),
        activation_class=ACTIVATIONS[activation],
    )
    return nn.Sequential(_inputs(env), net)


def continuous_actions(env: EnvBase) -> bool:
    return env.action_spec_unbatched.dtype.is_floating_point


def policy_actor(algo, env: EnvBase) -> ProbabilisticActor:
    """pi(a | s) as a ProbabilisticActor that also writes the log-probability of its action
    (PPO's importance ratio needs the one of the collecting policy)."""
    spec = env.action_spec_unbatched
    if not continuous_actions(env):
        logits = _mlp(env, int(spec.space.n), algo.hidden, algo.activation)
        module = TensorDictModule(logits, in_keys=["observation"], out_keys=["logits"])
        return ProbabilisticActor(
            module,
            in_keys=["logits"],
            distribution_class=torch.distributions.Categorical,
            spec=spec,
            return_log_prob=True,
        )
    dims = int(spec.shape[-1])
    net = nn.Sequential(
        _mlp(env, dims, algo.hidden, algo.activation),
        AddStateIndependentNormalScale(dims, init_value=algo.init_log_std),
    )
    module = TensorDictModule(net, in_keys=["observation"], out_keys=["loc", "scale"])
    return ProbabilisticActor(
        module,
        in_keys=["loc", "scale"],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": spec.space.low, "high": spec.space.high},
        spec=spec,
        return_log_prob=True,
    )


def value_network(algo, env: EnvBase) -> ValueOperator:
    """V(s): an MLP of the same shape as the policy's, with its own weights."""
    return ValueOperator(_mlp(env, 1, algo.hidden, algo.activation), in_keys=["observation"])


def zero_value(env: EnvBase) -> ValueOperator:
    return ValueOperator(nn.Sequential(_inputs(env), ZeroValue()), in_keys=["observation"])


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


def checkpoint(actor, critic, optim, progress: dict, window, frames: int) -> dict:
    """What a policy-gradient checkpoint holds (the resumed run continues from it)."""
    return {
        "actor": actor.state_dict(),
        "critic": critic.state_dict(),
        "optimizer": optim.state_dict(),
        "progress": {**progress, "frames": frames},
        "recent_returns": list(window.recent),
    }


def restore(saved: dict, actor, critic, optim, progress: dict, window) -> None:
    actor.load_state_dict(saved["actor"])
    critic.load_state_dict(saved["critic"])
    optim.load_state_dict(saved["optimizer"])
    progress.update(saved["progress"])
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

    params: list[torch.Tensor]
    optim: torch.optim.Optimizer
    progress: dict
    """Counters: frames, episodes, updates (restored on resume)."""
    window: Window
    collector: object
    books: loop.Bookkeeping


def start(session, env, eval_env, actor, critic, loss, reference=None) -> OnPolicyRun:
    """Adam over the loss's parameters, the counters and statistics (restored from the
    checkpoint on resume), the collector for the frames still to collect, the bookkeeping."""
    params = list(loss.parameters())
    optim = torch.optim.Adam(params, lr=session.cfg.algo.lr)
    progress = {"frames": session.start_frames, "episodes": 0, "updates": 0}
    window = Window()
    if session.resume_state is not None:
        with session.restoring():
            restore(session.resume_state, actor, critic, optim, progress, window)
    collector = components.collector(session.cfg, env, actor, progress["frames"])

    def state(frames: int) -> dict:
        return checkpoint(actor, critic, optim, progress, window, frames)

    books = loop.Bookkeeping(session, actor, eval_env, window, progress, state, reference)
    return OnPolicyRun(params, optim, progress, window, collector, books)
