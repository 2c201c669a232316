"""`rlpipe export RUN_DIR format=torchscript|onnx [checkpoint=C] [out=FILE]`: a run's greedy
policy as a file that needs neither rlpipe nor TorchRL, and ``export.json`` beside it.

The policy is the one `rlpipe eval` builds from the checkpoint (the delivered one unless
``checkpoint`` names another): a module from a batch of observations [B, ...] (as the run's
env gives them: rlpipe applies no normalisation of its own) to a batch of actions [B] (int64:
the greedy action) or [B, A] (float32: a continuous policy's deterministic action, its squashed
mean). It is traced through the very TorchRL modules eval runs (``torch.jit.trace`` for
TorchScript, ``torch.onnx.export`` for ONNX, with a dynamic batch dimension), so both compute
what eval computes. A finite world's table policy becomes a lookup module. export.json names
the observation entries, the encoding, the actions and what they mean, the checkpoint and the
rlpipe and torch versions.
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDict
from torch import nn
from torchrl.envs import EnvBase, ExplorationType, set_exploration_type
from torchrl.modules import ProbabilisticActor, TanhNormal

from rlpipe import __version__
from rlpipe.config import RlpipeError
from rlpipe.envs import LanderEnv
from rlpipe.run import worlds
from rlpipe.run.fileio import write_json
from rlpipe.run.seeding import stream
from rlpipe.tabular.runs import TablePolicy

from .policies import checkpoint_policy, run_checkpoint

FORMATS = {"torchscript": ".pt", "onnx": ".onnx"}
CONTINUOUS_LANDER_ACTIONS = ("main_throttle", "lateral_throttle")
"""Gymnasium's continuous LunarLander: main engine off below 0, 50% to 100% from 0 to 1; side
engines off for |lateral| < 0.5, left below -0.5, right above 0.5."""
GYM_ACTIONS = {"LunarLander-v3": ("nothing", "left_engine", "main_engine", "right_engine")}
GYM_OBSERVATIONS = {
    "LunarLander-v3": ("x", "y", "vx", "vy", "angle", "angular_velocity", "left_leg", "right_leg")
}
OPSET = 18


class TensorDictPolicy(nn.Module):
    """Observation tensor in, action tensor out, through a TorchRL policy module."""

    def __init__(self, policy: nn.Module):
        super().__init__()
        self.policy = policy

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        td = TensorDict({"observation": observation}, batch_size=observation.shape[:1])
        return self.policy(td)["action"]


class SquashedMean(nn.Module):
    """A TanhNormal policy's deterministic action, as TorchRL computes it: the mean squashed by
    TorchRL's safe tanh (clamped within one float resolution of +-1), then scaled to the
    bounds when they are not [-1, 1]. (Traced as it is, TorchRL's safe tanh is a Python
    autograd function, which TorchScript cannot save.)"""

    def __init__(self, loc_and_scale: nn.Module, low: torch.Tensor, high: torch.Tensor):
        super().__init__()
        self.net = loc_and_scale
        self.register_buffer("low", low.clone())
        self.register_buffer("high", high.clone())
        self.rescale = bool((low != -1).any() or (high != 1).any())

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        loc = self.net(observation)[0]
        limit = 1.0 - torch.finfo(loc.dtype).resolution
        action = loc.tanh().clamp(-limit, limit)
        if self.rescale:
            action = (self.high + self.low) / 2 + (self.high - self.low) / 2 * action
        return action


class TableActions(nn.Module):
    """A finite world's greedy table: the action of the state the observation encodes (a
    one-hot vector [B, S] or a state index [B])."""

    def __init__(self, actions: torch.Tensor, one_hot: bool):
        super().__init__()
        self.register_buffer("actions", actions.long())
        self.one_hot = one_hot

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        state = observation.argmax(-1) if self.one_hot else observation.long()
        return self.actions[state]


def greedy_module(cfg, policy: Any, run_dir: str) -> nn.Module:
    """The run's policy as a plain module (observation -> action)."""
    if isinstance(policy, TablePolicy):
        if policy.actions is None:
            raise RlpipeError(
                f"run {run_dir!r} holds a stochastic policy table ({cfg.algo.name} of the "
                f"{getattr(cfg.algo, 'policy', '?')} policy); allowed: a run whose policy is "
                "greedy (a solver's or a learner's)"
            )
        return TableActions(policy.actions, cfg.env.observation == "one_hot").eval()
    if not isinstance(policy, nn.Module):
        raise RlpipeError(f"run {run_dir!r}: algo {cfg.algo.name} has no exportable policy")
    head = policy.module[-1] if isinstance(policy, ProbabilisticActor) else None
    if head is not None and head.distribution_class is TanhNormal:
        bounds = head.distribution_kwargs
        return SquashedMean(policy.module[0].module, bounds["low"], bounds["high"]).eval()
    return TensorDictPolicy(policy).eval()


def export_run(
    run_dir: str, format: str, checkpoint_choice: str = "delivered", out: str | None = None
) -> Path:
    """Write the policy file and export.json beside it; returns the policy file's path."""
    if format not in FORMATS:
        raise RlpipeError(
            f"format={format!r} is not allowed; allowed: {', '.join(FORMATS)} (rlpipe export "
            "RUN_DIR format=torchscript)"
        )
    if format == "onnx":
        _require_onnx()
    cfg, payload = run_checkpoint(run_dir, checkpoint_choice)
    target = Path(out) if out else Path(run_dir) / "export" / f"policy{FORMATS[format]}"
    if target.is_dir():
        raise RlpipeError(f"out={str(target)!r} is a folder; allowed: a file name")
    env = worlds.make_env(cfg.env, num_envs=2, seed=stream(cfg.seed, "test"))
    try:
        module = greedy_module(cfg, checkpoint_policy(cfg, payload, env), run_dir)
        example = env.reset()["observation"]
        meta = describe(cfg, env, example, payload, run_dir, checkpoint_choice)
    finally:
        env.close()
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.tmp")
    try:
        with quiet(), torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            if format == "torchscript":
                torch.jit.save(torch.jit.trace(module, (example,), check_trace=False), str(tmp))
            else:
                _onnx(module, example, tmp)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    meta["files"] = {**_previous_files(target.parent, meta), format: target.name}
    write_json(target.parent / "export.json", meta)
    return target


def describe(
    cfg, env: EnvBase, example: torch.Tensor, payload: dict, run_dir: str, choice: str
) -> dict[str, Any]:
    """export.json's content (without ``files``)."""
    spec = env.action_spec_unbatched
    continuous = spec.dtype.is_floating_point
    names = _observation_names(cfg, env, example)
    action: dict[str, Any] = {"dtype": str(spec.dtype).removeprefix("torch.")}
    if continuous:
        meanings = CONTINUOUS_LANDER_ACTIONS if isinstance(env, LanderEnv) else None
        action |= {
            "kind": "continuous (the deterministic action: the policy's squashed mean)",
            "shape": list(spec.shape),
            "low": spec.space.low.tolist(),
            "high": spec.space.high.tolist(),
            "meanings": list(meanings)
            if meanings
            else [f"action[{i}]" for i in range(spec.shape[-1])],
        }
    else:
        action |= {"kind": "discrete (the greedy action)", "n": int(spec.space.n)}
        action["meanings"] = _action_names(cfg, env, int(spec.space.n))
    return {
        "run": str(Path(run_dir).resolve()),
        "experiment": payload["experiment"],
        "env": cfg.env.name if cfg.env.name != "gym" else f"gym {cfg.env.id}",
        "algo": cfg.algo.name,
        "checkpoint": {
            "choice": choice,
            "kind": payload.get("kind", "step"),
            "frames": payload["frames"],
        },
        "observation": {
            "input": "observation",
            "shape": ["batch", *example.shape[1:]],
            "dtype": str(example.dtype).removeprefix("torch."),
            "names": names,
            "encoding": getattr(cfg.env, "observation", "as the env returns it"),
            "normalisation": None,
            "note": "as the run's env returns it: rlpipe applies no normalisation of its own "
            "(the lander's and Gymnasium's LunarLander's are normalised by the env itself)",
        },
        "action": {"output": "action", **action},
        "versions": {"rlpipe": __version__, "torch": torch.__version__},
    }


def _observation_names(cfg, env: EnvBase, example: torch.Tensor) -> list[str]:
    if cfg.env.name in worlds.FINITE_ENVS:
        labels = [str(s) for s in worlds.finite_world(cfg.env).state_labels]
        return labels if cfg.env.observation == "one_hot" else ["state index"]
    names = getattr(env, "observation_names", None) or GYM_OBSERVATIONS.get(
        getattr(cfg.env, "id", "")
    )
    width = example.shape[-1] if example.ndim > 1 else 1
    return list(names) if names else [f"observation[{i}]" for i in range(width)]


def _action_names(cfg, env: EnvBase, n: int) -> list[str]:
    if cfg.env.name in worlds.FINITE_ENVS:
        return list(worlds.finite_world(cfg.env).action_labels)
    if isinstance(env, LanderEnv):
        return list(env.batch.task.action_names)
    return list(GYM_ACTIONS.get(getattr(cfg.env, "id", ""), [f"action {i}" for i in range(n)]))


def _previous_files(folder: Path, meta: dict) -> dict[str, str]:
    """The other format's file of the same run and checkpoint, exported before into the folder
    (export.json then lists both)."""
    try:
        before = json.loads((folder / "export.json").read_text())
    except (OSError, json.JSONDecodeError):
        return {}
    same = all(before.get(k) == meta[k] for k in ("run", "checkpoint"))
    return dict(before.get("files", {})) if same else {}


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Tracing and ONNX's exporter warn about what does not apply here (constants in the
    trace of a fixed-size batch, a missing torchvision) and log their progress: hush them."""
    loggers = [logging.getLogger(name) for name in ("torch.onnx", "torch._dynamo", "torch.export")]
    levels = [logger.level for logger in loggers]
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        for logger in loggers:
            logger.setLevel(logging.ERROR)
        try:
            yield
        finally:
            for logger, level in zip(loggers, levels):
                logger.setLevel(level)


def _onnx(module: nn.Module, example: torch.Tensor, path: Path) -> None:
    batch = torch.export.Dim("batch", min=1)
    program = torch.onnx.export(
        module,
        (example,),
        input_names=["observation"],
        output_names=["action"],
        dynamic_shapes=({0: batch},),
        opset_version=OPSET,
        dynamo=True,
        verbose=False,
    )
    program.save(str(path))


def _require_onnx() -> None:
    try:
        import onnx  # noqa: F401
        import onnxscript  # noqa: F401
    except ImportError:
        raise RlpipeError(
            "format=onnx needs onnx and onnxscript, which are not installed; allowed: "
            "format=torchscript, or pip install 'rlpipe[export]'"
        ) from None
