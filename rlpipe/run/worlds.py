"""The worlds of a run: ``ENVS``, the one place that maps ``env.name`` to a factory of batched
TorchRL envs (tests are parametrized over it), and the training and evaluation envs a run
builds from them."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from torchrl.envs import EnvBase, RewardSum, StepCounter, TransformedEnv

from rlpipe.config import ConfigError
from rlpipe.envs import CartoonWalker, GridWorld, LanderEnv, MarsRover

EVAL_SEED_OFFSET = 10_000
"""Evaluation envs draw from seed + this, apart from the training envs' streams."""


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


def _finite_env(env_cfg, num_envs: int, seed: int | None) -> EnvBase:
    env = finite_world(env_cfg).torchrl_env(num_envs, env_cfg.observation, seed=seed)
    return TransformedEnv(env, StepCounter(max_steps=env_cfg.max_steps))


def _lander_env(env_cfg, num_envs: int, seed: int | None) -> EnvBase:
    options = dict(env_cfg.options)
    if env_cfg.max_steps is not None:
        options["max_steps"] = env_cfg.max_steps
    try:
        return LanderEnv(
            num_envs=num_envs,
            task=env_cfg.task,
            continuous=env_cfg.continuous,
            seed=seed,
            **options,
        )
    except (TypeError, ValueError) as err:
        raise ConfigError("env.options", dict(env_cfg.options), str(err), "is refused") from None


def _gym_env(env_cfg, num_envs: int, seed: int | None) -> EnvBase:
    """TorchRL's GymEnv; several copies as a synchronous Gymnasium vector env in this process
    (GymEnv's own num_envs uses AsyncVectorEnv subprocesses: 4,000 vs 12,500 frames/s for
    LunarLander-v3 on 2 cores, measured)."""
    import gymnasium as gym
    from torchrl.envs import GymEnv, GymWrapper

    if num_envs > 1:
        vector = gym.vector.SyncVectorEnv(
            [lambda: gym.make(env_cfg.id, **env_cfg.kwargs)] * num_envs,
            autoreset_mode=gym.vector.AutoresetMode.DISABLED,
        )
        env = GymWrapper(vector, categorical_action_encoding=True)
    else:
        env = GymEnv(env_cfg.id, categorical_action_encoding=True, **env_cfg.kwargs)
    if seed is not None:
        env.set_seed(seed)
    if env_cfg.max_steps is not None:
        env = TransformedEnv(env, StepCounter(max_steps=env_cfg.max_steps))
    return env


ENVS: dict[str, Callable[[Any, int, int | None], EnvBase]] = {
    "mars_rover": _finite_env,
    "grid_world": _finite_env,
    "cartoon_walker": _finite_env,
    "lander": _lander_env,
    "gym": _gym_env,
}
FINITE_ENVS = ("mars_rover", "grid_world", "cartoon_walker")


def make_env(env_cfg, num_envs: int | None = None, seed: int | None = None) -> EnvBase:
    """A batched TorchRL env for ``env_cfg`` (num_envs defaults to the config's)."""
    return ENVS[env_cfg.name](env_cfg, num_envs or env_cfg.num_envs, seed)


def with_episode_returns(env: EnvBase) -> TransformedEnv:
    """The env with TorchRL's RewardSum, so finished episodes carry ("next", "episode_reward")
    for the training statistics (parts.episodes.Window)."""
    if isinstance(env, TransformedEnv):
        return env.append_transform(RewardSum())
    return TransformedEnv(env, RewardSum())


def evaluation_env(cfg) -> EnvBase:
    """The greedy evaluation's env: its own seed stream, as many copies as episodes allow."""
    return make_env(
        cfg.env,
        num_envs=min(cfg.eval.num_envs, cfg.eval.episodes),
        seed=cfg.seed + EVAL_SEED_OFFSET,
    )
