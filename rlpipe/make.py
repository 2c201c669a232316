"""Factories and registries: the one place that maps config names to code.

``ENVS`` maps ``env.name`` to a factory of batched TorchRL envs; ``ALGOS`` maps ``algo.name`` to
its training loop and the policy it leaves behind. Tests are parametrized over both.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from torchrl.envs import EnvBase, StepCounter, TransformedEnv

from rlpipe.config import ConfigError, RunConfig

EVAL_SEED_OFFSET = 10_000
"""Evaluation envs draw from seed + this, apart from the training envs' streams."""


# ---------------------------------------------------------------- environments
def finite_world(env_cfg):
    """The FiniteMDP a finite env config describes (start given in the texts' numbering)."""
    from rlpipe.envs import CartoonWalker, GridWorld, MarsRover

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
    from rlpipe.envs import LanderEnv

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


# ---------------------------------------------------------------- algorithms
@dataclass(frozen=True)
class Algorithm:
    """A training loop, the policy its checkpoint holds, and the envs it runs on."""

    train: Callable[..., dict]
    policy: Callable[..., Any]
    envs: tuple[str, ...] | None = None
    """env.name values it accepts; None: any env."""
    relative_goal: bool = False
    """Measures policy iteration on finite worlds, so eval.goal_fraction can set its goal."""
    discrete_actions: bool = False
    """Needs discrete actions (a Q-value per action)."""


class Registry(Mapping):
    """name -> object, given as "module:attribute" and imported on first use (so the algorithm
    modules can import this one)."""

    def __init__(self, entries: dict[str, str]):
        self._entries, self._loaded = dict(entries), {}

    def __getitem__(self, name: str):
        if name not in self._loaded:
            module, attribute = self._entries[name].split(":")
            self._loaded[name] = getattr(importlib.import_module(module), attribute)
        return self._loaded[name]

    def __iter__(self):
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)


ALGOS: Registry = Registry(
    {
        **{
            name: "rlpipe.tabular_runs:DP"
            for name in (
                "value_iteration",
                "q_value_iteration",
                "policy_iteration",
                "policy_evaluation",
            )
        },
        **{
            name: "rlpipe.tabular_runs:LEARNER"
            for name in ("q_learning", "sarsa", "sarsa_lambda", "mc_control", "td0")
        },
        "dqn": "rlpipe.dqn:ALGORITHM",
        "reinforce": "rlpipe.reinforce:ALGORITHM",
        **{name: "rlpipe.actor_critic:ALGORITHM" for name in ("a2c", "ppo")},
    }
)


def check_compatible(cfg: RunConfig) -> None:
    """Refuse, before any file is written, an algorithm on an env it cannot run on, a start
    state the world does not have, and env ids nothing knows."""
    algo = ALGOS[cfg.algo.name]
    if algo.envs is not None and cfg.env.name not in algo.envs:
        raise ConfigError(
            "env",
            cfg.env.name,
            f"for algo {cfg.algo.name}: one of " + ", ".join(algo.envs),
            "does not fit the algorithm",
        )
    if cfg.env.name in FINITE_ENVS:
        finite_world(cfg.env)
    if cfg.eval.goal_fraction is not None and not (
        algo.relative_goal and cfg.env.name in FINITE_ENVS
    ):
        raise ConfigError(
            "eval.goal_fraction",
            cfg.eval.goal_fraction,
            "null unless the algorithm measures a reference on a finite world (reinforce)",
            f"does not fit algo {cfg.algo.name} on env {cfg.env.name}",
        )
    _check_collection(cfg)
    if cfg.env.name == "gym":
        import gymnasium as gym

        if cfg.env.id not in gym.registry:
            raise ConfigError(
                "env.id",
                cfg.env.id,
                "a registered Gymnasium id such as LunarLander-v3, CartPole-v1 or rlpipe/Lander-v0",
                "is unknown",
            )
    if cfg.env.name in ("lander", "gym"):  # built once: their options are checked on building
        _check_actions(cfg, _probe_env(cfg.env))


def _probe_env(env_cfg) -> EnvBase:
    """A one-world env of ``env_cfg``; what its factory refuses becomes one line."""
    try:
        return make_env(env_cfg, num_envs=1)
    except ConfigError:
        raise
    except Exception as err:  # noqa: BLE001 - whatever gymnasium.make raises for bad kwargs
        cause = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise ConfigError(
            "env.kwargs",
            dict(env_cfg.kwargs),
            f"keyword arguments and values {env_cfg.id} takes",
            f"is refused ({cause})",
        ) from None


def _check_actions(cfg: RunConfig, env: EnvBase) -> None:
    try:
        discrete = not env.action_spec_unbatched.dtype.is_floating_point
    finally:
        env.close()
    if ALGOS[cfg.algo.name].discrete_actions and not discrete:
        lander = cfg.env.name == "lander"
        key, value = ("env.continuous", True) if lander else ("env.id", cfg.env.id)
        raise ConfigError(
            key,
            value,
            f"an env with discrete actions for algo {cfg.algo.name} (one Q-value per action)",
            "has continuous actions",
        )


def _check_collection(cfg: RunConfig) -> None:
    """Workers and backends the run can use (Ray installed, DQN, whole sync batches)."""
    c = cfg.collector
    if c.backend == "ray":
        from rlpipe.distributed import require_ray

        require_ray("collector.backend")
    elif c.ray_address is not None:
        raise ConfigError(
            "collector.ray_address",
            c.ray_address,
            "null unless collector.backend=ray",
            "is set but collector.backend is local",
        )
    if not c.remote:
        return
    key, value = ("collector.workers", c.workers) if c.workers > 1 else ("collector.backend", "ray")
    if cfg.algo.name != "dqn":
        raise ConfigError(
            key, value, "1 and local for algo " + cfg.algo.name, "serves algo dqn only (so far)"
        )
    if not c.sync and cfg.algo.train_on == "episode_end":
        raise ConfigError(
            "collector.sync",
            False,
            "true with algo.train_on=episode_end (its episode stacks follow each env's row)",
            "does not fit",
        )
    if c.sync and c.frames_per_batch % c.workers:
        raise ConfigError(
            "collector.frames_per_batch",
            c.frames_per_batch,
            f"a multiple of collector.workers ({c.workers}) with collector.sync=true",
            "does not split evenly",
        )
