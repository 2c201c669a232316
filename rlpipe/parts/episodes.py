"""Episode bookkeeping every family shares: training statistics (``Window``: the episodes of a
batch, the last 100 returns) and the paper's episode stacks (``EpisodeStacks``: whole episodes
handed over as they end)."""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict

from rlpipe.run.progress import RECENT_EPISODES, RunState


class Window:
    """Training statistics since the last log row; the last 100 episode returns go to the run
    state ``state`` (its ``recent``).

    With a ``solve_at`` return, the lecture lab's "solved" is checked at every episode's end:
    ``state.solved`` becomes (episodes, frames) of the first episode after which the last 100
    average at least that much (episodes in the order they ended; frames where that episode
    ended)."""

    def __init__(self, solve_at: float | None = None, state: RunState | None = None):
        self.values: dict[str, list[float]] = {}
        self.returns: list[float] = []
        self.lengths: list[float] = []
        self.successes: list[bool] = []
        self.state = state or RunState()
        self.solve_at = solve_at
        self.episodes = self.state.progress.episodes  # a resumed run's count goes on
        self.action_counts: torch.Tensor | None = None

    def add(self, metrics: dict) -> None:
        for key, value in metrics.items():
            self.values.setdefault(key, []).append(float(value))

    def add_episodes(self, batch, frames_before: int = 0) -> int:
        """Record the episodes that end in ``batch`` (collected after ``frames_before``
        frames), and what the batch's actions and Q-values say (``add_actions``); returns how
        many episodes ended."""
        self.add_actions(batch)
        done = batch["next", "done"].squeeze(-1)
        count = int(done.sum())
        if count:
            returns = batch["next", "episode_reward"].squeeze(-1)[done].tolist()
            self.returns += returns
            if self.solve_at is None or self.state.solved is not None:
                self.state.recent.extend(returns)
            else:
                self._check_solved(batch, done, frames_before)
            self.episodes += count
            keys = batch.keys(True)
            if ("next", "step_count") in keys:
                self.lengths += batch["next", "step_count"].squeeze(-1)[done].float().tolist()
            if ("next", "success") in keys:
                self.successes += batch["next", "success"].squeeze(-1)[done].tolist()
        return count

    def add_actions(self, batch) -> None:
        """Discrete actions: counted, for the spread of the actions the behaviour policy took
        (``train/action_entropy`` in nats, ``train/action_top_share``: a collapse to one action
        shows in both); Q-values (DQN, PQN): the batch's mean max_a Q(s, a) (``train/q_max``,
        the learner's own estimate of the return, which runs away when the bootstrap does; 0 while
        the collector takes its random frames, which fill the policy's outputs with zeros)."""
        action = batch.get("action", None)
        if action is not None and not action.dtype.is_floating_point:
            frames = batch["next", "done"].numel()
            index = action.reshape(-1) if action.numel() == frames else action.argmax(-1)
            counts = torch.bincount(index.reshape(-1).long())
            if self.action_counts is not None:
                size = max(len(counts), len(self.action_counts))
                counts = torch.nn.functional.pad(counts, (0, size - len(counts)))
                counts += torch.nn.functional.pad(
                    self.action_counts, (0, size - len(self.action_counts))
                )
            self.action_counts = counts
        values = batch.get("action_value", None)
        if values is not None:
            self.add({"train/q_max": values.max(-1).values.mean()})

    def _check_solved(self, batch, done, frames_before: int) -> None:
        """Add the batch's episodes to the last 100 in the order they ended, checking the
        average after each."""
        where = done.nonzero()  # [..., t] of each end, in row order
        order = torch.argsort(where[:, -1], stable=True)
        returns = batch["next", "episode_reward"].squeeze(-1)
        per_step = done[..., 0].numel()  # frames a time step of the batch holds
        for k, position in enumerate(where[order].tolist()):
            self.state.recent.append(float(returns[tuple(position)]))
            if self.state.solved is None and self.criterion_holds():
                frames = frames_before + (position[-1] + 1) * per_step
                self.state.solved = (self.episodes + k + 1, frames)

    def recent_mean(self) -> float | None:
        """The average of the last 100 episode returns, once there are 100."""
        recent = self.state.recent
        return float(np.mean(recent)) if len(recent) == RECENT_EPISODES else None

    def criterion_holds(self) -> bool:
        """Whether the last 100 returns average at least ``solve_at`` (the lab's "solved")."""
        mean = self.recent_mean()
        return self.solve_at is not None and mean is not None and mean >= self.solve_at

    def flush(self) -> dict[str, float]:
        out = {k: float(np.mean(v)) for k, v in self.values.items()}
        if self.returns:
            out["train/episode_return"] = float(np.mean(self.returns))
        if self.lengths:
            out["train/episode_length"] = float(np.mean(self.lengths))
        if self.successes:
            out["train/success_rate"] = float(np.mean(self.successes))
        if (mean := self.recent_mean()) is not None:
            out["train/return_last_100"] = mean
        if self.action_counts is not None:
            share = self.action_counts.double() / self.action_counts.sum()
            nonzero = share[share > 0]
            out["train/action_entropy"] = float(-(nonzero * nonzero.log()).sum())
            out["train/action_top_share"] = float(share.max())
        self.values, self.returns, self.lengths, self.successes = {}, [], [], []
        self.action_counts = None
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
