"""The policy a run leaves behind, re-created from its folder for analysis: the latest
checkpoint's greedy policy on a fresh env (as `rlpipe eval` builds it), and for a finite world
the action it takes in every state."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase

from rlpipe.algos.registry import ALGOS
from rlpipe.config import RlpipeError
from rlpipe.run import checkpoint, worlds
from rlpipe.run.folder import RunFolder
from rlpipe.run.session import compose_resume

Policy = Callable[[TensorDictBase], TensorDictBase]


def run_policy(run_dir: str, num_envs: int, seed: int | None = None) -> tuple[Any, Any, Policy]:
    """(config, env, policy) of a run's latest checkpoint; the env has ``num_envs`` copies seeded
    like `rlpipe eval`'s (seed + EVAL_SEED_OFFSET) unless ``seed`` is given. Close the env."""
    composed = compose_resume(run_dir, [])
    cfg = composed.cfg
    latest = checkpoint.latest(RunFolder(run_dir).checkpoints)
    if latest is None:
        raise RlpipeError(
            f"run folder {run_dir!r} has no checkpoint yet; allowed: a run that saved one"
        )
    payload = checkpoint.load(latest, composed.experiment)
    seed = cfg.seed + worlds.EVAL_SEED_OFFSET if seed is None else seed
    env = worlds.make_env(cfg.env, num_envs=num_envs, seed=seed)
    return cfg, env, ALGOS[cfg.algo.name].policy(cfg, payload["state"], env)


@torch.no_grad()
def finite_policy_table(run_dir: str) -> np.ndarray:
    """The action a finite-world run's policy takes in each state [S], asked of every state at
    once (the observation in the run's encoding, and the state index, as the env gives them)."""
    cfg, env, policy = run_policy(run_dir, num_envs=1)
    env.close()
    if cfg.env.name not in worlds.FINITE_ENVS:
        raise RlpipeError(f"run {run_dir!r} is not on a finite world (env {cfg.env.name!r})")
    mdp = worlds.finite_world(cfg.env)
    states = torch.arange(mdp.n_states)
    observation = states if cfg.env.observation == "index" else torch.eye(mdp.n_states)
    td = TensorDict(
        {
            "observation": observation,
            "state": states,
            "action_mask": torch.from_numpy(mdp.action_mask),
        },
        batch_size=[mdp.n_states],
    )
    return policy(td)["action"].reshape(mdp.n_states).numpy().astype(int)
