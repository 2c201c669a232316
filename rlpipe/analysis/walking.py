"""How far and how fast a policy walks the MuJoCo walker: whole episodes on a ``WalkerEnv``, the
torso's forward distance, the episode's duration and whether it fell (the return alone mixes
distance and falls: 56 per metre, -10 a fall).

Walker i's k-th episode is its k-th draw, as in ``rlpipe.run.evaluate.run_episodes`` (which
plays each walker's episodes back to back), so on a run's test stream they are the very test
episodes of its summary.json (``rlpipe.analysis.policies.run_policy`` builds that env and the
delivered policy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from rlpipe.envs import WalkerEnv
from rlpipe.run import stats
from rlpipe.run.evaluate import SAFETY_STEPS, Policy


@dataclass
class Walks:
    """Per episode: return, forward distance of the torso (m), duration (s), and a fall."""

    returns: np.ndarray
    distances: np.ndarray
    seconds: np.ndarray
    fell: np.ndarray

    @property
    def speeds(self) -> np.ndarray:
        """Forward speed of each episode (m/s): its distance over its duration."""
        return self.distances / self.seconds

    def summary(self, prefix: str = "walk") -> dict[str, float]:
        """Means with their bootstrap 95% intervals (speed, distance, return) and the share of
        episodes that fell with its Wilson interval."""
        out: dict[str, float] = {f"{prefix}/episodes": int(len(self.returns))}
        for name, values in (
            ("mean_speed", self.speeds),
            ("mean_distance", self.distances),
            ("mean_return", self.returns),
        ):
            low, high = stats.mean_interval(values)
            out |= {f"{prefix}/{name}": float(values.mean())}
            out |= {f"{prefix}/{name}_low": low, f"{prefix}/{name}_high": high}
        falls = int(self.fell.sum())
        out[f"{prefix}/fall_rate"] = falls / len(self.fell)
        low, high = stats.wilson_interval(falls, len(self.fell))
        out |= {f"{prefix}/fall_rate_low": low, f"{prefix}/fall_rate_high": high}
        return out


@torch.no_grad()
def walk(env: WalkerEnv, policy: Policy, episodes: int) -> Walks:
    """Play ``episodes`` whole episodes of ``policy`` on ``env`` (rounds of one episode per
    walker) and measure them. Walkers whose episode ended keep being stepped, unmeasured, until
    the round ends (the env does not reset them: their distance stays theirs)."""
    if not isinstance(env, WalkerEnv):
        raise ValueError(f"env is a {type(env).__name__}: expected a WalkerEnv")
    n, dt = env.batch_size[0], env.batch.physics.control_dt
    columns: dict[str, list] = {"returns": [], "distances": [], "seconds": [], "fell": []}
    while len(columns["returns"]) < episodes:
        take = min(n, episodes - len(columns["returns"]))
        for name, values in zip(columns, _one_round(env, policy, n, dt)):
            columns[name] += values[:take].tolist()
    return Walks(*(np.array(columns[name]) for name in columns))


def _one_round(env: WalkerEnv, policy: Policy, n: int, dt: float):
    td = env.reset()
    start = env.torso_x
    distance, returns = np.zeros(n), np.zeros(n)
    steps, fell = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    for _ in range(SAFETY_STEPS):
        td = env.step(policy(td))
        nxt = td["next"]
        done = nxt["done"].reshape(n).numpy()
        returns += np.where(active, nxt["reward"].reshape(n).double().numpy(), 0.0)
        steps += active
        fell |= active & nxt["terminated"].reshape(n).numpy()
        # A finished walker is not reset here, so its torso stays where its episode ended.
        distance = np.where(active, env.torso_x - start, distance)
        active &= ~done
        if not active.any():
            break
        td = step_mdp(td)
    return returns, distance, steps * dt, fell
