"""Greedy evaluation: whole episodes on a batched env, their statistics, and videos.

Each env of the batch plays exactly one episode per round: a finished env is reset and its
further steps are ignored until the round ends, so short episodes are not over-represented in the
statistics (and vector envs that refuse to step a finished episode are never asked to).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase

SAFETY_STEPS = 100_000
"""Upper bound on steps of one round, for an env without a time limit."""


@dataclass
class EpisodeStats:
    returns: np.ndarray
    lengths: np.ndarray
    successes: np.ndarray | None
    frames: list[list[np.ndarray]] = field(default_factory=list)
    """Rendered frames of the first episodes, one list per recorded episode."""

    def summary(self, prefix: str = "eval") -> dict[str, float]:
        out = {
            f"{prefix}/mean_return": float(self.returns.mean()),
            f"{prefix}/std_return": float(self.returns.std()),
            f"{prefix}/episodes": int(len(self.returns)),
            f"{prefix}/mean_length": float(self.lengths.mean()),
        }
        if self.successes is not None:
            out[f"{prefix}/success_rate"] = float(self.successes.mean())
        return out


Policy = Callable[[TensorDictBase], TensorDictBase]


@torch.no_grad()
def run_episodes(
    env: EnvBase,
    policy: Policy,
    episodes: int,
    record: int = 0,
    render: Callable[[int], np.ndarray] | None = None,
) -> EpisodeStats:
    """Play ``episodes`` whole episodes with ``policy``; render the first ``record`` of them."""
    n = env.batch_size[0] if env.batch_size else 1
    returns, lengths, successes, videos = [], [], [], []
    while len(returns) < episodes:
        take = min(n, episodes - len(returns))
        keep = min(max(record - len(videos), 0), take) if render else 0
        ret, length, success, frames = _one_round(env, policy, n, keep, render)
        returns += ret[:take].tolist()
        lengths += length[:take].tolist()
        successes += success[:take].tolist() if success is not None else []
        videos += frames
    has_success = len(successes) == len(returns)
    return EpisodeStats(
        np.array(returns),
        np.array(lengths),
        np.array(successes, dtype=bool) if has_success else None,
        videos,
    )


def _one_round(env, policy, n, keep, render):
    td = env.reset()
    ret = torch.zeros(n, dtype=torch.float64)
    length = torch.zeros(n, dtype=torch.int64)
    active = torch.ones(n, dtype=torch.bool)
    success = None
    frames = [[render(i)] for i in range(keep)]
    for _ in range(SAFETY_STEPS):
        td, td_next = env.step_and_maybe_reset(policy(td))
        nxt = td["next"]
        reward = nxt["reward"].reshape(n).double()
        done = nxt["done"].reshape(n)
        ret += torch.where(active, reward, 0.0)
        length += active.long()
        if "success" in nxt:
            if success is None:
                success = torch.zeros(n, dtype=torch.bool)
            success |= nxt["success"].reshape(n) & active & done
        for i in range(keep):
            if active[i] and not done[i]:  # a finished lander has already been reset
                frames[i].append(render(i))
        active &= ~done
        if not active.any():
            break
        td = td_next
    return ret.numpy(), length.numpy(), None if success is None else success.numpy(), frames


def save_video(frames: list[np.ndarray], path: Path, fps: int) -> Path:
    """Write frames as an H.264 mp4 (imageio's ffmpeg)."""
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp.mp4")
    with imageio.get_writer(
        tmp, fps=fps, codec="libx264", quality=7, macro_block_size=8, ffmpeg_log_level="error"
    ) as writer:
        for frame in frames:
            writer.append_data(frame)
    tmp.replace(path)
    return path
