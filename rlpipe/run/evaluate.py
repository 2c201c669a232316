"""Greedy evaluation: whole episodes on a batched env, their statistics, and videos.

Each env of the batch plays its share of the episodes back to back (a finished env is reset and
goes on with its next one) and is ignored once its share is played. Which episodes count is fixed
before any is played, so short episodes are not over-represented in the statistics.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase

from rlpipe.envs import LanderEnv, WalkerEnv

from . import stats, video

RENDERING_ENVS = (LanderEnv, WalkerEnv)
"""Batched envs whose ``render(index)`` draws one member (and ``render_fps`` says its rate)."""
SAFETY_STEPS = 100_000
"""Upper bound on steps of one round, for an env without a time limit."""


@dataclass
class EpisodeStats:
    returns: np.ndarray
    lengths: np.ndarray
    successes: np.ndarray | None
    frames: list[list[np.ndarray]] = field(default_factory=list)
    """Rendered frames of the first episodes, one list per recorded episode."""
    render_error: str | None = None
    """Why rendering stopped, if it failed mid-way (the episodes went on, unrecorded)."""

    def summary(self, prefix: str = "eval") -> dict[str, float]:
        """Flat figures: mean return with its bootstrap 95% interval (``_low``, ``_high``), and
        the success rate with its Wilson 95% interval where the task defines success."""
        low, high = stats.mean_interval(self.returns)
        out = {
            f"{prefix}/mean_return": float(self.returns.mean()),
            f"{prefix}/mean_return_low": low,
            f"{prefix}/mean_return_high": high,
            f"{prefix}/std_return": float(self.returns.std()),
            f"{prefix}/episodes": int(len(self.returns)),
            f"{prefix}/mean_length": float(self.lengths.mean()),
        }
        if self.successes is not None:
            wins, n = int(self.successes.sum()), len(self.successes)
            out[f"{prefix}/success_rate"] = wins / n
            out[f"{prefix}/success_rate_low"], out[f"{prefix}/success_rate_high"] = (
                stats.wilson_interval(wins, n)
            )
        return out


Policy = Callable[[TensorDictBase], TensorDictBase]


@dataclass
class Recorded:
    """An evaluation with videos: its statistics, the mp4 files written, and why there are
    fewer videos than asked for (None if there are not)."""

    stats: EpisodeStats
    videos: list[Path]
    skipped: str | None


def recorded_episodes(
    env: EnvBase, policy: Policy, episodes: int, videos: int, folder: Path, stem: str
) -> Recorded:
    """``run_episodes`` with mp4 videos of the first ``videos`` episodes in ``folder`` where
    the env renders (the lander, the walker). A renderer that cannot start or fails costs only
    the videos: one warning line (video.py), and ``skipped`` names the cause."""
    render = _Deferred(env) if isinstance(env, RENDERING_ENVS) and videos else None
    problem = video.renderer_problem() if render else None
    if problem:
        video.warn_skipped(problem)
        render = None
    try:
        stats = run_episodes(env, policy, episodes, record=videos if render else 0, render=render)
    finally:
        if render is not None:
            render.close()
    if stats.render_error:
        problem = f"rendering failed mid-evaluation ({stats.render_error})"
        video.warn_skipped(problem)
    written = video.save_videos(stats.frames, folder, stem, env.render_fps) if render else []
    if stats.frames and len(written) < len(stats.frames):
        problem = problem or "some videos could not be written (see the warnings)"
    return Recorded(stats, written, problem)


@torch.no_grad()
def run_episodes(
    env: EnvBase,
    policy: Policy,
    episodes: int,
    record: int = 0,
    render: Callable[[int], np.ndarray] | None = None,
) -> EpisodeStats:
    """Play ``episodes`` whole episodes with ``policy``; render the first ``record`` of them.

    ``render(i)`` returns world i's frame, or a Future of it (``_Deferred``). Rendering is an
    extra: if it fails, the recording stops (its frames are dropped, the error kept in
    ``render_error``) and the episodes go on."""
    n = env.batch_size[0] if env.batch_size else 1
    guarded = _Guarded(render) if render else None
    played = _back_to_back(env, policy, n, episodes, record if guarded else 0, guarded)
    if guarded is not None:
        played.frames, played.render_error = guarded.resolve(played.frames), guarded.error
    return played


class _Deferred:
    """``env.render`` in two halves: world i's state is copied at the step (``env.snapshot``)
    and drawn on a worker thread (``env.draw``), which returns a Future of the frame. MuJoCo's
    renderer releases the GIL, so the drawing runs on another core beside the stepping."""

    def __init__(self, env):
        self.env, self.pool = env, ThreadPoolExecutor(max_workers=1)

    def __call__(self, index: int) -> Future:
        return self.pool.submit(self.env.draw, self.env.snapshot(index))

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class _Guarded:
    """A render function whose first failure is kept and turns every later call into None."""

    def __init__(self, render: Callable[[int], np.ndarray]):
        self.render, self.error = render, None
        self._last: Future | None = None

    def __call__(self, index: int) -> np.ndarray | Future | None:
        if self.error is not None:
            return None
        try:
            frame = self.render(index)
        except Exception as err:  # noqa: BLE001 - any renderer failure: no video, same episodes
            self._failed(err)
            return None
        last = self._last  # a deferred frame's failure, as soon as it is seen
        if last is not None and last.done() and last.exception() is not None:
            self._failed(last.exception())
            return None
        self._last = frame if isinstance(frame, Future) else None
        return frame

    def resolve(self, episodes: list[list]) -> list[list[np.ndarray]]:
        """The episodes' frames with every Future waited for; [] once any drawing failed."""
        out = []
        for frames in episodes:
            try:
                out.append([f.result() if isinstance(f, Future) else f for f in frames])
            except Exception as err:  # noqa: BLE001 - as in __call__
                self._failed(err)
            if self.error is not None:
                return []
        return out

    def _failed(self, err: BaseException) -> None:
        if self.error is None:
            first = str(err).strip().splitlines()
            self.error = f"{type(err).__name__}: {first[0]}" if first else type(err).__name__


def _back_to_back(env, policy, n, episodes, record, render) -> EpisodeStats:
    """Each of the ``n`` worlds plays its share of the ``episodes`` one after another (world i
    its episodes i, i + n, i + 2n, ...), so no world waits for the slowest episode of a round:
    the evaluation lasts as long as the longest share, not the sum of each round's longest
    episode. Which episodes count is fixed before they are played (each world's first ones on
    its own stream), so short episodes are not over-represented. Episode k * n + i is world i's
    k-th; the first ``record`` of them are rendered."""
    quota = torch.full((n,), episodes // n, dtype=torch.int64)
    quota[: episodes % n] += 1
    ret = torch.zeros(n, dtype=torch.float64)
    length = torch.zeros(n, dtype=torch.int64)
    count = torch.zeros(n, dtype=torch.int64)
    returns = np.zeros(episodes)
    lengths = np.zeros(episodes, dtype=np.int64)
    successes = None
    videos: dict[int, list[np.ndarray]] = {}

    def start_recording(worlds) -> None:
        for i in worlds:
            index = int(count[i]) * n + i
            if index < record and not render.error:
                videos[index] = [render(i)]

    td = env.reset()
    start_recording(range(min(n, record)))
    for _ in range(SAFETY_STEPS * max(1, int(quota.max()))):
        td, td_next = env.step_and_maybe_reset(policy(td))
        nxt = td["next"]
        counting = count < quota
        done = nxt["done"].reshape(n) & counting
        ret += torch.where(counting, nxt["reward"].reshape(n).double(), 0.0)
        length += counting.long()
        for i in range(min(n, record)):  # a finished lander has already been reset
            index = int(count[i]) * n + i
            if index in videos and not done[i] and not render.error:
                videos[index].append(render(i))
        finished = done.nonzero().flatten().tolist()
        if finished:
            index = (count[finished] * n + torch.tensor(finished)).numpy()
            returns[index] = ret[finished].numpy()
            lengths[index] = length[finished].numpy()
            success = nxt.get("success", None)
            if success is not None:
                if successes is None:
                    successes = np.zeros(episodes, dtype=bool)
                successes[index] = success.reshape(n)[finished].numpy()
            ret[finished], length[finished] = 0.0, 0
            count[finished] += 1
            start_recording(finished)
        if bool((count >= quota).all()):
            break
        td = td_next
    return EpisodeStats(returns, lengths, successes, [videos[k] for k in sorted(videos)])
