"""Episode bookkeeping every family shares: training statistics (``Window``: the episodes of a
batch, the last 100 returns) and the paper's episode stacks (``EpisodeStacks``: whole episodes
handed over as they end)."""

from __future__ import annotations

from collections import deque

import numpy as np
import torch
from tensordict import TensorDict

RECENT_EPISODES = 100
"""Episodes in the lecture lab's "solved" average (train/return_last_100)."""


class Window:
    """Training statistics since the last log row, and the last 100 episode returns."""

    def __init__(self):
        self.values: dict[str, list[float]] = {}
        self.returns: list[float] = []
        self.lengths: list[float] = []
        self.successes: list[bool] = []
        self.recent: deque[float] = deque(maxlen=RECENT_EPISODES)

    def add(self, metrics: dict) -> None:
        for key, value in metrics.items():
            self.values.setdefault(key, []).append(float(value))

    def add_episodes(self, batch) -> int:
        """Record the episodes that end in ``batch``; returns how many did."""
        done = batch["next", "done"].squeeze(-1)
        count = int(done.sum())
        if count:
            returns = batch["next", "episode_reward"].squeeze(-1)[done].tolist()
            self.returns += returns
            self.recent.extend(returns)
            keys = batch.keys(True)
            if ("next", "step_count") in keys:
                self.lengths += batch["next", "step_count"].squeeze(-1)[done].float().tolist()
            if ("next", "success") in keys:
                self.successes += batch["next", "success"].squeeze(-1)[done].tolist()
        return count

    def flush(self) -> dict[str, float]:
        out = {k: float(np.mean(v)) for k, v in self.values.items()}
        if self.returns:
            out["train/episode_return"] = float(np.mean(self.returns))
        if self.lengths:
            out["train/episode_length"] = float(np.mean(self.lengths))
        if self.successes:
            out["train/success_rate"] = float(np.mean(self.successes))
        if len(self.recent) == RECENT_EPISODES:
            out["train/return_last_100"] = float(np.mean(self.recent))
        self.values, self.returns, self.lengths, self.successes = {}, [], [], []
        return out


class EpisodeStacks:
    """Per-env experience stacks (the paper's Algorithm 1): transitions pile up until their
    episode ends; then the whole episode is handed over, to be trained on once and dropped."""

    def __init__(self):
        self.pending: dict[int, list[TensorDict]] = {}

    def push(self, batch: TensorDict) -> list[TensorDict]:
        """Add a collected batch ([envs, time], [workers, envs, time] or [time]); return the
        episodes it finishes."""
        if batch.ndim > 2:  # a Ray sync batch: the same rows every time, worker by worker
            batch = batch.reshape(-1, batch.shape[-1])
        batch = batch if batch.ndim == 2 else batch.unsqueeze(0)
        finished = []
        for i in range(batch.shape[0]):
            rows = batch[i]
            ends = rows["next", "done"].reshape(-1).nonzero().reshape(-1).tolist()
            start = 0
            for end in ends:
                parts = [*self.pending.pop(i, []), rows[start : end + 1]]
                finished.append(torch.cat(parts))
                start = end + 1
            if start < rows.shape[0]:
                self.pending.setdefault(i, []).append(rows[start:])
        return finished
