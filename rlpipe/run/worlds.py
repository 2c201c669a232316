"""The worlds of a run: ``ENVS``, the one place that maps ``env.name`` to a factory of batched
TorchRL envs (tests are parametrized over it), and the envs a run builds from them, each seeded
from its own stream (seeding.py): training worlds, validation, confirmation and test episodes.

Every factory takes a ``numpy.random.SeedSequence`` (or an int, or None) and gives member ``i``
of the batch its own stream spawned from it (the MuJoCo and finite worlds do so themselves;
Gymnasium envs get one integer seed per copy). ``Generators`` saves and restores the worlds'
generators (a module every checkpoint of an in-process loop holds), so that a resumed run
continues the training episode stream instead of replaying it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch
from torchrl.envs import (
    Compose,
    EnvBase,
    GymWrapper,
    RewardSum,
    StepCounter,
    Transform,
    TransformedEnv,
)

from rlpipe.config import ConfigError
from rlpipe.envs import CartoonWalker, FiniteMDP, GridWorld, LanderEnv, MarsRover, WalkerEnv
from rlpipe.envs.seeding import Seed, int_seeds
from rlpipe.envs.walker.abstraction import count_transitions, finite_mdp_from_counts

from .seeding import stream


# ---------------------------------------------------------------- environments
def finite_world(env_cfg):
    """The FiniteMDP a finite env config describes (start given in the texts' numbering)."""
    start = {} if env_cfg.start is None else {"start_state": env_cfg.start}
    try:
        if env_cfg.name == "mars_rover":
            return MarsRover(misstep_prob=env_cfg.misstep_prob, **start)
        if env_cfg.name == "grid_world":
            return GridWorld(**start)
        return CartoonWalker(**start)
    except ValueError as err:
        raise ConfigError(
            "env.start",
            env_cfg.start,
            str(err).split("allowed: ")[-1],
            "is not a state of this world",
        ) from None


def _finite_env(env_cfg, num_envs: int, seed: Seed) -> EnvBase:
    env = finite_world(env_cfg).torchrl_env(num_envs, env_cfg.observation, seed=seed)
    return TransformedEnv(env, StepCounter(max_steps=env_cfg.max_steps))


def _with_options(env_cfg, make, **kwargs) -> EnvBase:
    """``make(**kwargs, **env.options)`` (with ``env.max_steps`` as the env's own time limit); an
    option the env refuses is one config error."""
    options = dict(env_cfg.options)
    if env_cfg.max_steps is not None:
        options["max_steps"] = env_cfg.max_steps
    try:
        return make(**kwargs, **options)
    except (MemoryError, TypeError, ValueError) as err:
        if isinstance(err, MemoryError) or "bad_alloc" in str(err):  # MuJoCo's out of memory
            raise ConfigError(
                "env.num_envs",
                kwargs.get("num_envs"),
                "fewer worlds, as many as fit in this machine's memory",
                f"needs more memory than there is ({type(err).__name__}: {err})",
            ) from None
        raise ConfigError("env.options", dict(env_cfg.options), str(err), "is refused") from None


def _lander_env(env_cfg, num_envs: int, seed: Seed) -> EnvBase:
    return _with_options(
        env_cfg,
        LanderEnv,
        num_envs=num_envs,
        task=env_cfg.task,
        continuous=env_cfg.continuous,
        seed=seed,
    )


def _walker_env(env_cfg, num_envs: int, seed: Seed) -> EnvBase:
    """The MuJoCo walker; its time limit is the env's own (no second one here)."""
    return _with_options(
        env_cfg,
        WalkerEnv,
        num_envs=num_envs,
        continuous=env_cfg.continuous,
        observation=env_cfg.observation,
        seed=seed,
    )


def _gym_env(env_cfg, num_envs: int, seed: Seed) -> EnvBase:
    """A Gymnasium env through TorchRL's GymWrapper; several copies as a synchronous Gymnasium
    vector env in this process (GymEnv's own num_envs uses AsyncVectorEnv subprocesses: 4,000
    vs 12,500 frames/s for LunarLander-v3 on 2 cores, measured). Copy ``i`` is seeded with an
    integer from stream ``i`` of ``seed`` (Gymnasium's vector env would seed copy i with s + i)."""
    import gymnasium as gym

    if num_envs > 1:
        env = gym.vector.SyncVectorEnv(
            [lambda: gym.make(env_cfg.id, **env_cfg.kwargs)] * num_envs,
            autoreset_mode=gym.vector.AutoresetMode.DISABLED,
        )
    else:
        env = gym.make(env_cfg.id, **env_cfg.kwargs)
    _seed_gymnasium(env, seed)
    wrapped = GymWrapper(env, categorical_action_encoding=True)
    transforms = []
    if env_cfg.max_steps is not None:
        transforms.append(StepCounter(max_steps=env_cfg.max_steps))
    if env_cfg.time_limit_terminates:
        transforms.append(TimeLimitTerminates())
    return TransformedEnv(wrapped, Compose(*transforms)) if transforms else wrapped


class TimeLimitTerminates(Transform):
    """A truncated step also terminates (``terminated |= truncated``): the time limit as gym
    before 0.26 reported it, so that the targets do not bootstrap past it. Both flags stay set:
    the episode is still counted as cut by the limit where a run reads ``truncated``."""

    def _step(self, tensordict, next_tensordict):
        terminated, truncated = next_tensordict["terminated"], next_tensordict.get("truncated")
        if truncated is not None:
            next_tensordict.set("terminated", terminated | truncated)
        return next_tensordict


def _seed_gymnasium(env, seed: Seed) -> None:
    """Seed a Gymnasium env or vector env, one integer per copy (its next resets continue)."""
    if seed is None:
        return
    copies = getattr(env, "num_envs", 1)
    seeds = int_seeds(seed, copies)
    env.reset(seed=seeds if hasattr(env, "num_envs") else seeds[0])


ENVS: dict[str, Callable[[Any, int, int | None], EnvBase]] = {
    "mars_rover": _finite_env,
    "grid_world": _finite_env,
    "cartoon_walker": _finite_env,
    "lander": _lander_env,
    "walker": _walker_env,
    "gym": _gym_env,
}
FINITE_ENVS = ("mars_rover", "grid_world", "cartoon_walker")
MODEL_ENVS = ("walker",)
"""Worlds without a model of their own: dynamic programming solves a finite model estimated
from their rollouts (``estimated_world``)."""


def make_env(env_cfg, num_envs: int | None = None, seed: Seed = None) -> EnvBase:
    """A batched TorchRL env for ``env_cfg`` (num_envs defaults to the config's)."""
    return ENVS[env_cfg.name](env_cfg, num_envs or env_cfg.num_envs, seed)


def learner_device(cfg) -> torch.device:
    """The device ``cfg.device`` names (auto: cuda where PyTorch finds a GPU)."""
    if cfg.device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(cfg.device)


class OnDevice:
    """A policy on ``device`` acting in worlds that step on the CPU: the data go there and the
    action comes back."""

    def __init__(self, policy, device: torch.device):
        self.policy, self.device = policy, device

    def __call__(self, td):
        if self.device.type == "cpu":
            return self.policy(td)
        out = self.policy(td.to(self.device))
        return td.set("action", out.get("action").cpu())


def estimated_world(cfg) -> tuple[FiniteMDP, dict[str, float]]:
    """The walker's 16-state model (and a 17th, terminal state for a fall) estimated from
    ``env.model_frames`` frames of uniformly random actions of ``env.num_envs`` walkers: the
    walkers on stream (seed, model, 0), the actions on (seed, model, 1). Returns the model and
    what it was estimated from (``model/*``: frames, the share of steps whose legs ended at
    their targets, the (state, action) pairs seen)."""
    env_cfg = cfg.env
    steps = max(1, env_cfg.model_frames // env_cfg.num_envs)
    env = make_env(env_cfg, seed=stream(cfg.seed, "model", 0))
    try:
        counts = count_transitions(env, steps, seed=stream(cfg.seed, "model", 1))
    finally:
        env.close()
    mdp = finite_mdp_from_counts(counts, env.batch.task.start_state)
    tried = counts.counts.sum(axis=2)
    figures = {
        "model/frames": steps * env_cfg.num_envs,
        "model/legs_at_targets": counts.agreement,
        "model/pairs_seen": int((tried > 0).sum()),
    }
    return mdp, figures


def with_episode_returns(env: EnvBase) -> TransformedEnv:
    """The env with TorchRL's RewardSum, so finished episodes carry ("next", "episode_reward")
    for the training statistics (parts.episodes.Window)."""
    if isinstance(env, TransformedEnv):
        return env.append_transform(RewardSum())
    return TransformedEnv(env, RewardSum())


def training_env(cfg, worker: int = 0, resumes: int = 0) -> TransformedEnv:
    """The training worlds of collection worker ``worker`` (0: the learner's own), with episode
    returns. ``resumes``: a worker in another process after the run's n-th resume starts a new
    stream (the learner's own env instead has its generators restored from the checkpoint)."""
    key = (worker, resumes) if resumes else (worker,)
    return with_episode_returns(make_env(cfg.env, seed=stream(cfg.seed, "train", *key)))


def episodes_env(cfg, purpose: str, episodes: int, index: int | None = None) -> EnvBase:
    """An env for ``episodes`` greedy episodes of ``purpose`` ("validation", "confirm" or
    "test"): as many copies as eval.num_envs allows, each copy on its own stream."""
    key = () if index is None else (index,)
    num_envs = min(cfg.eval.num_envs, episodes)
    return make_env(cfg.env, num_envs=num_envs, seed=stream(cfg.seed, purpose, *key))


def reseed(env: EnvBase, seed: np.random.SeedSequence) -> None:
    """Put ``env``'s worlds back at the start of ``seed``'s streams (the validation episodes are
    the same at every evaluation)."""
    base = env.base_env if isinstance(env, TransformedEnv) else env
    if isinstance(base, GymWrapper):
        _seed_gymnasium(base._env, seed)
    else:
        base.set_seed(seed, static_seed=True)


def _gymnasium_generators(base: GymWrapper) -> list[np.random.Generator]:
    gym_env = base._env
    copies = getattr(gym_env, "envs", [gym_env])
    return [copy.unwrapped.np_random for copy in copies]


def generator_states(env: EnvBase) -> list[dict[str, Any]]:
    """The states of the generators ``env``'s worlds draw from (a checkpoint keeps them)."""
    base = env.base_env if isinstance(env, TransformedEnv) else env
    if isinstance(base, GymWrapper):
        return [g.bit_generator.state for g in _gymnasium_generators(base)]
    return base.generator_states()


class Generators:
    """The generators of ``env``'s worlds as a module a checkpoint holds: a resumed run's
    training worlds continue the episode stream where the checkpoint left it (the learner's own
    env; workers in other processes start new streams)."""

    def __init__(self, env: EnvBase):
        self.env = env

    def state_dict(self) -> dict[str, Any]:
        return {"states": generator_states(self.env)}

    def load_state_dict(self, saved: dict[str, Any]) -> None:
        set_generator_states(self.env, saved["states"])


def set_generator_states(env: EnvBase, states: list[dict[str, Any]]) -> None:
    base = env.base_env if isinstance(env, TransformedEnv) else env
    if isinstance(base, GymWrapper):
        generators = _gymnasium_generators(base)
        if len(states) != len(generators):
            raise ValueError(f"{len(states)} generator states for {len(generators)} worlds")
        for generator, state in zip(generators, states):
            generator.bit_generator.state = state
        return
    base.set_generator_states(states)
