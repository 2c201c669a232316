"""The policy a run leaves behind, re-created from its folder for analysis: the delivered
checkpoint's greedy policy (or the one named) on the run's test worlds, as `rlpipe eval` builds
it, and for a finite world (or the walker's 16 leg states) the action it takes in every state."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase

from rlpipe.algos.registry import ALGOS
from rlpipe.config import RlpipeError
from rlpipe.envs.walker.abstraction import NUM_STATES as WALKER_STATES
from rlpipe.run import checkpoint, worlds
from rlpipe.run.folder import RunFolder
from rlpipe.run.seeding import stream
from rlpipe.run.session import compose_resume

Policy = Callable[[TensorDictBase], TensorDictBase]


def run_checkpoint(run_dir: str, choice: str = "delivered") -> tuple[Any, dict[str, Any]]:
    """(config, checkpoint payload, with its "path") of the checkpoint ``choice`` names
    (checkpoint.chosen: delivered by default, latest, best, confirmed, or a frame count) of a
    run folder."""
    composed = compose_resume(run_dir, [])
    path = checkpoint.chosen(RunFolder(run_dir).checkpoints, choice)
    if path is None:
        what = "no checkpoint yet" if choice == "delivered" else f"no {choice} checkpoint"
        raise RlpipeError(
            f"run folder {run_dir!r} has {what}; allowed: a run that saved one "
            f"(checkpoint={', '.join(checkpoint.CHOICES)} or a frame count it saved)"
        )
    return composed.cfg, {**checkpoint.load(path, composed.experiment), "path": path}


def checkpoint_policy(cfg, payload: dict[str, Any], env) -> Policy:
    """The policy of a checkpoint (``run_checkpoint``'s payload) on ``env``; modules that do
    not fit it end with one line naming the checkpoint."""
    with checkpoint.restoring(payload["path"]):
        return ALGOS[cfg.algo.name].policy(cfg, payload["modules"], env)


def run_policy(
    run_dir: str, num_envs: int, seed=None, choice: str = "delivered"
) -> tuple[Any, Any, Policy]:
    """(config, env, policy) of a run's delivered policy (or the checkpoint ``choice`` names);
    the env has ``num_envs`` copies on the run's test stream (as `rlpipe eval`) unless ``seed``
    is given. Close the env."""
    cfg, payload = run_checkpoint(run_dir, choice)
    seed = stream(cfg.seed, "test") if seed is None else seed
    env = worlds.make_env(cfg.env, num_envs=num_envs, seed=seed)
    return cfg, env, checkpoint_policy(cfg, payload, env)


@torch.no_grad()
def finite_policy_table(run_dir: str) -> np.ndarray:
    """The action a finite-world run's policy takes in each state [S], asked of every state at
    once (the observation in the run's encoding, and the state index, as the env gives them)."""
    cfg, env, policy = run_policy(run_dir, num_envs=1)
    env.close()
    if cfg.env.name in worlds.MODEL_ENVS and _asks_states(cfg):
        n = WALKER_STATES  # the walker: its 16 leg states (the fall is no state it acts in)
        states = torch.arange(n)
        entries = {"observation": states, "state": states}
    elif cfg.env.name in worlds.FINITE_ENVS:
        mdp = worlds.finite_world(cfg.env)
        n, states = mdp.n_states, torch.arange(mdp.n_states)
        observation = states if cfg.env.observation == "index" else torch.eye(n)
        entries = {
            "observation": observation,
            "state": states,
            "action_mask": torch.from_numpy(mdp.action_mask),
        }
    else:
        raise RlpipeError(
            f"run {run_dir!r} acts on no finite set of states (env {cfg.env.name!r}); allowed: "
            "a finite world, or the walker with a tabular policy or env.observation=index"
        )
    td = TensorDict(entries, batch_size=[n])
    return policy(td)["action"].reshape(n).numpy().astype(int)


def _asks_states(cfg) -> bool:
    """Whether a walker run's policy acts on the 16-state index: a table of DP, or a network
    fed the index."""
    return ALGOS[cfg.algo.name].envs is not None or cfg.env.observation == "index"
