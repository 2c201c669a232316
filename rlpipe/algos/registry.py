"""The algorithm registry: ``ALGOS`` maps ``algo.name`` to its training loop and the policy its
checkpoint holds (tests are parametrized over it), the checks that an algorithm fits the env
and the collection asked for, and ``train_run``: check, then train.

It sits above every algorithm family (rlpipe.algos.*, rlpipe.tabular.runs): the analysis wing
and the command line read it; nothing below does.
"""

from __future__ import annotations

import torch
from torchrl.envs import EnvBase

from rlpipe.config import Composed, ConfigError, RunConfig
from rlpipe.run import session
from rlpipe.run.session import Algorithm
from rlpipe.run.worlds import FINITE_ENVS, MODEL_ENVS, finite_world, make_env
from rlpipe.scale.collectors import require_ray
from rlpipe.tabular.runs import DP, LEARNER

from . import actor_critic, dqn, pqn, reinforce

ALGOS: dict[str, Algorithm] = {
    **dict.fromkeys(
        ("value_iteration", "q_value_iteration", "policy_iteration", "policy_evaluation"), DP
    ),
    **dict.fromkeys(("q_learning", "sarsa", "sarsa_lambda", "mc_control", "td0"), LEARNER),
    "dqn": dqn.ALGORITHM,
    "pqn": pqn.ALGORITHM,
    "reinforce": reinforce.ALGORITHM,
    **dict.fromkeys(("a2c", "ppo"), actor_critic.ALGORITHM),
}


def train_run(composed: Composed) -> int:
    """Check that the run's algorithm fits its env and collection, then train it to the end;
    returns the process exit code."""
    check_compatible(composed.cfg)
    return session.train(composed, ALGOS[composed.cfg.algo.name])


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
    estimated = cfg.env.name in MODEL_ENVS and algo is DP  # DP on an estimated model
    if (estimated or cfg.eval.goal_fraction is not None) and _continuous_walker(cfg):
        raise ConfigError(
            "env.continuous",
            True,
            "false: the walker's 16-state model is counted over the lecture's 4 actions "
            f"({'algo ' + cfg.algo.name if estimated else 'eval.goal_fraction'} solves it)",
            "does not fit",
        )
    if cfg.eval.goal_fraction is not None and not (
        algo.relative_goal and cfg.env.name in FINITE_ENVS + MODEL_ENVS
    ):
        raise ConfigError(
            "eval.goal_fraction",
            cfg.eval.goal_fraction,
            "null unless the algorithm measures a reference on a finite world or the walker "
            "(reinforce)",
            f"does not fit algo {cfg.algo.name} on env {cfg.env.name}",
        )
    if cfg.eval.goal_on == "train_last_100" and not algo.training_returns:
        raise ConfigError(
            "eval.goal_on",
            "train_last_100",
            "eval for the dynamic-programming and tabular runs (they keep no training returns)",
            f"does not fit algo {cfg.algo.name}",
        )
    if cfg.device != "cpu" and not algo.any_device:
        raise ConfigError(
            "device",
            cfg.device,
            f"cpu for algo {cfg.algo.name}",
            f"serves algo {_having('any_device')} only (so far)",
        )
    if cfg.device != "cpu" and cfg.collector.remote:
        raise ConfigError(
            "device",
            cfg.device,
            "cpu with collector.workers > 1 or backend ray",
            "is for a learner that collects in its own process (so far)",
        )
    if cfg.device == "cuda" and not torch.cuda.is_available():
        raise ConfigError("device", "cuda", "cpu or auto (PyTorch finds no GPU here)", "is absent")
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
    if cfg.env.name in ("lander", "walker", "gym"):  # built once: options checked on building
        _check_actions(cfg, _probe_env(cfg.env))


def _having(capability: str) -> str:
    """The algorithms that declare ``capability`` (for the error lines)."""
    return ", ".join(name for name, algo in ALGOS.items() if getattr(algo, capability))


def _continuous_walker(cfg: RunConfig) -> bool:
    return cfg.env.name in MODEL_ENVS and cfg.env.continuous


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
        own = cfg.env.name in ("lander", "walker")  # rlpipe's own MuJoCo worlds
        key, value = ("env.continuous", True) if own else ("env.id", cfg.env.id)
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
    if not ALGOS[cfg.algo.name].remote_collection:
        raise ConfigError(
            key,
            value,
            "1 and local for algo " + cfg.algo.name,
            f"serves algo {_having('remote_collection')} only (so far)",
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
