"""Stable-Baselines3's DQN under rlpipe's own evaluation protocol (rlpipe/run/protocol.py), so
that a comparison is like for like: the same validation, confirmation and test episodes (the
same Gymnasium worlds from the same seed streams), the same best-checkpoint and confirmation
rules, the delivered policy on the same 1000 test episodes, and training clocks that stop while
evaluating in both.

``SB3Session`` gives the Protocol what it asks of an rlpipe session (config, checkpoints folder,
the run state, clocks, logging into a list); the SB3 model's Q-network is the module its
checkpoints hold.
"""

from __future__ import annotations

import contextlib
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from rlpipe.config import compose_run
from rlpipe.run import checkpoint
from rlpipe.run.progress import RunState
from rlpipe.run.protocol import Protocol
from rlpipe.run.seeding import integer, stream

ZOO = dict(
    learning_rate=6.3e-4,
    batch_size=128,
    buffer_size=50_000,
    learning_starts=0,
    gamma=0.99,
    target_update_interval=250,
    train_freq=4,
    gradient_steps=-1,
    exploration_fraction=0.12,
    exploration_final_eps=0.1,
    policy_kwargs=dict(net_arch=[256, 256]),
)
"""The RL Zoo's tuned DQN for LunarLander (hyperparams/dqn.yml; its n_timesteps is 1e5)."""


class _Folder:
    def __init__(self, path: Path):
        self.path, self.checkpoints, self.videos = path, path / "checkpoints", path / "videos"


class SB3Session:
    """The part of rlpipe's Session that the Protocol uses, for an SB3 model."""

    def __init__(self, cfg, folder: Path):
        self.cfg, self.run, self.experiment = cfg, _Folder(folder), "sb3_dqn"
        self.state, self.rows = RunState(goal_return=cfg.eval.goal_return), []
        self.modules: dict = {}
        self._t0 = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self._t0

    @contextlib.contextmanager
    def evaluating(self):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.state.eval_seconds += time.perf_counter() - t0

    def record(self, figures: dict, frames: int, prefix: str | None = None) -> None:
        if prefix is not None:
            figures = {prefix + "/" + k.removeprefix("eval/"): v for k, v in figures.items()}
        elapsed = self.elapsed()
        clocks = {"time/elapsed_s": elapsed, "time/train_s": elapsed - self.state.eval_seconds}
        self.rows.append({"step": frames, **figures, **clocks})

    def validated(self, frames: int, best: tuple[float, ...]) -> None:
        """After a validation: an SB3 run has no validation hook (rlpipe tune's), so nothing."""

    def save(self, frames: int, kind: str = "step", score=None) -> None:
        run = self.state.state_dict()
        checkpoint.save(
            self.run.checkpoints, self.experiment, frames, self.elapsed(), run, self.modules, 1,
            kind, score,
        )  # fmt: skip


class SB3Policy:
    """An SB3 model as a TorchRL policy on rlpipe's batched worlds (its greedy action)."""

    def __init__(self, model):
        self.model = model

    def __call__(self, td):
        action, _ = self.model.predict(td["observation"].numpy(), deterministic=True)
        return td.set("action", torch.as_tensor(np.asarray(action)).reshape(td.batch_size))


def run_sb3(seed: int, frames: int, overrides: tuple[str, ...] = ()) -> dict:
    """SB3's DQN (RL Zoo settings) on LunarLander-v3 for ``frames`` frames, judged by rlpipe's
    protocol with lunarlander_box2d_dqn's evaluation settings; a summary.json-like dict, with
    the validation rows under "rows"."""
    import gymnasium as gym
    from stable_baselines3 import DQN
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(1)
    cfg = compose_run(
        [
            "experiment=lunarlander_box2d_dqn",
            f"seed={seed}",
            f"collector.total_frames={frames}",
            "eval.video_episodes=0",
            *overrides,
        ]
    ).cfg
    with tempfile.TemporaryDirectory() as tmp:
        session = SB3Session(cfg, Path(tmp))
        env = gym.make(cfg.env.id, **cfg.env.kwargs)
        model = DQN(
            "MlpPolicy",
            env,
            seed=integer(stream(seed, "train", 0), 32),
            **ZOO,
            verbose=0,
            device="cpu",
        )  # fmt: skip  (SB3 seeds its env with it)
        policy = SB3Policy(model)

        session.modules = {"q_net": model.policy}
        protocol = Protocol(session)
        every = cfg.eval.every_frames

        class Validate(BaseCallback):
            def _on_step(self) -> bool:
                if self.num_timesteps % every == 0:
                    protocol.validate(policy, self.num_timesteps)
                return True

        model.learn(total_timesteps=frames, callback=Validate())
        if frames % every:
            protocol.validate(policy, frames)
        session.save(frames)

        def delivered(saved: dict, _env) -> SB3Policy:
            model.policy.load_state_dict(saved["q_net"])
            return policy

        summary = protocol.final(frames, delivered)
        return {
            **summary,
            **session.state.summary(),
            "time/total_s": session.elapsed(),
            "time/train_s": session.elapsed() - session.state.eval_seconds,
            "train/frames": frames,
            "rows": session.rows,
        }
