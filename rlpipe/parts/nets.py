"""Networks, built from config and the env's specs: the Q-network (``MLP`` -> ``QValueActor``,
optional dueling head, optional LayerNorm after each hidden layer), the policy
(``ProbabilisticActor``: a ``Categorical`` over discrete actions, a ``TanhNormal`` with a
state-independent scale for bounded continuous ones) and the value network (``ValueOperator``;
REINFORCE without a baseline gets ``ZeroValue``, so that one code path, TorchRL's GAE at
lambda = 1, gives the reward-to-go with or without a baseline).
"""

from __future__ import annotations

import torch
from tensordict.nn import AddStateIndependentNormalScale, TensorDictModule
from torch import nn
from torchrl.envs import EnvBase
from torchrl.modules import MLP, ProbabilisticActor, QValueActor, TanhNormal, ValueOperator

ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU, "sigmoid": nn.Sigmoid}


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
    """A QValueActor over an MLP giving Q(s, a) for every action in one forward pass; with
    ``algo.layer_norm`` (PQN) each hidden layer is Linear -> LayerNorm -> activation."""
    obs_dim, actions = observation_dim(env), n_actions(env)
    activation = ACTIVATIONS[algo.activation]
    if getattr(algo, "dueling", False):
        net = DuelingHead(obs_dim, actions, list(algo.hidden), activation)
    else:
        norm = {}
        if getattr(algo, "layer_norm", False):
            shapes = [{"normalized_shape": width} for width in algo.hidden]
            norm = {"norm_class": nn.LayerNorm, "norm_kwargs": shapes}
        net = MLP(
            in_features=obs_dim,
            out_features=actions,
            num_cells=list(algo.hidden),
            activation_class=activation,
            **norm,
        )
    if getattr(algo, "init", "torch") == "keras":
        keras_init(net)
    return QValueActor(
        net, in_keys=["observation"], spec=env.action_spec_unbatched, action_space="categorical"
    )


def keras_init(net: nn.Module) -> None:
    """Keras' Dense defaults on every Linear layer of ``net``: Glorot-uniform weights (within
    sqrt(6 / (fan_in + fan_out))) and zero biases."""
    for layer in net.modules():
        if isinstance(layer, nn.Linear):
            nn.init.xavier_uniform_(layer.weight)
            nn.init.zeros_(layer.bias)


class StateIndex(nn.Module):
    """The lecture's "single valued array" input: a state index 0..n-1 as one float, the index
    itself. Not scaled into [0, 1]: a gait alternates actions between neighbouring indices, and
    at PyTorch's initial weights (|w| <= 1 for one input) the hidden units of a scaled index are
    almost linear in it, so REINFORCE stayed in gaits that go nowhere (docs/design.md)."""

    def __init__(self, n_states: int):
        super().__init__()
        self.n_states = n_states

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return observation.unsqueeze(-1).float()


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
