"""Greedy landings of a lander run, recorded step by step for analysis (`rlpipe report`, notebook
04): where the lander went, what it fired, what its Q-values were, and how it touched down.

Positions and velocities are decoded from the observations, as each task defines them (land:
Gymnasium's normalization, in model units with height above the pad; the paper's tasks: its
500 x 500 px scene), so they mean what the policy saw. Each task's success limits are in
``SCENES``, taken from the task modules.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import torch
from tensordict import TensorDictBase

from rlpipe.config import RlpipeError
from rlpipe.envs.lander import LanderEnv, land, paper
from rlpipe.envs.lander.task_base import MAIN

from .policies import run_policy


@dataclass(frozen=True)
class Scene:
    """A task's scene and success limits, in the units its trajectories are drawn in."""

    units: str
    x_range: tuple[float, float]
    y_top: float
    pad: tuple[float, float] | None
    """Success needs the feet between these x (land: the flags)."""
    touchdown_speed: float | None
    """Success needs |vx| and |vy| at or under this at touchdown (direct landing)."""
    tilt_limit_deg: float | None
    """Success needs the tilt from upright at or under this at touchdown (direct landing)."""
    lands: bool = True
    """False for stable control, whose episodes should never touch the ground."""


SCENES = {
    "land": Scene(
        "units",
        (-land.X_SCALE, land.X_SCALE),
        land.SCENE_TOP / land.OBS_SCALE[1] + land.LEG_DOWN,
        (-land.PAD_HALF_WIDTH, land.PAD_HALF_WIDTH),
        None,
        None,
    ),
    "direct_landing": Scene(
        "px",
        (0.0, paper.SCENE_PX),
        paper.SCENE_PX,
        None,
        paper.SUCCESS_SPEED_PX,
        float(np.degrees(np.arcsin(paper.HEADING_COS_LIMIT))),
    ),
    "stable_control": Scene(
        "px", (0.0, paper.SCENE_PX), paper.SCENE_PX, None, None, None, lands=False
    ),
}


def decode(task: str, obs: np.ndarray) -> dict[str, np.ndarray]:
    """x, y (height), vx, vy, tilt (deg from upright, counter-clockwise) and ground contact of
    observations [..., obs_dim], in the task's units (see SCENES)."""
    obs = np.asarray(obs, dtype=np.float64)
    if task == "land":
        q = obs / land.OBS_SCALE + land.OBS_OFFSET
        contact = (obs[..., 6] > 0) | (obs[..., 7] > 0)
        return {
            "x": q[..., 0],
            "y": q[..., 1],
            "vx": q[..., 2],
            "vy": q[..., 3],
            "tilt": np.degrees(q[..., 4]),
            "contact": contact,
        }
    cos_h, sin_h = obs[..., 5], obs[..., 6]
    return {
        "x": obs[..., 7] * paper.SCENE_PX,
        "y": obs[..., 8] * paper.SCENE_PX,
        "vx": obs[..., 0] * paper.SPEED_SCALE,
        "vy": obs[..., 1] * paper.SPEED_SCALE,
        "tilt": np.degrees(np.arctan2(-cos_h, sin_h)),  # heading = 90 deg + tilt
        "contact": np.zeros(obs.shape[:-1], dtype=bool),  # the paper's inputs have none
    }


@dataclass
class Landing:
    """One greedy episode: T steps, T + 1 observations (the start included)."""

    task: str
    observations: np.ndarray
    actions: np.ndarray
    thrust: np.ndarray
    """Main-engine throttle of each step, 0..1."""
    rewards: np.ndarray
    q_values: np.ndarray | None
    """[T, actions] if the policy writes "action_value" (a Q-network)."""
    success: bool
    truncated: bool

    @cached_property
    def state(self) -> dict[str, np.ndarray]:
        """The observations decoded (see decode)."""
        return decode(self.task, self.observations)

    @property
    def start(self) -> dict[str, float]:
        return {k: float(v[0]) for k, v in self.state.items() if k != "contact"}

    @property
    def episode_return(self) -> float:
        return float(self.rewards.sum())

    @property
    def touchdown(self) -> int | None:
        """The observation index at which the lander first touched the ground: the first leg
        contact (land), else the last step of an episode that ended inside the scene (a crash,
        or the paper's touchdown); None if it never came down."""
        state = self.state
        contact = np.flatnonzero(state["contact"][1:])
        if contact.size:
            return int(contact[0]) + 1
        scene = SCENES[self.task]
        x, y = state["x"][-1], state["y"][-1]
        inside = scene.x_range[0] < x < scene.x_range[1] and y < scene.y_top
        return len(self.actions) if inside and not self.truncated else None

    def touchdown_state(self) -> dict[str, float] | None:
        """Position and tilt at touchdown, velocity at the start of the touchdown step (the
        paper's success test reads that velocity)."""
        t = self.touchdown
        if t is None:
            return None
        state = self.state
        return {
            "x": float(state["x"][t]),
            "tilt": float(state["tilt"][t]),
            "vx": float(state["vx"][t - 1]),
            "vy": float(state["vy"][t - 1]),
        }


@torch.no_grad()
def record_landings(
    env: LanderEnv, policy: Callable[[TensorDictBase], TensorDictBase]
) -> list[Landing]:
    """Play one greedy episode on each lander of ``env`` (a ``LanderEnv``) and record it.
    Finished landers are reset and their further steps ignored, as in ``rlpipe.run.evaluate``."""
    task = env.batch.task
    n = env.batch_size[0]
    td = env.reset()
    obs, actions, thrust, rewards, q_values = [td["observation"].numpy().copy()], [], [], [], []
    length = np.zeros(n, dtype=int)
    success = np.zeros(n, dtype=bool)
    truncated = np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    for _ in range(task.max_steps):
        td = policy(td)
        action = td["action"].numpy().copy()
        actions.append(action)
        thrust.append(task.commands(task.check_action(action))[:, MAIN])
        if "action_value" in td.keys():  # noqa: SIM118 - a TensorDict, not a dict
            q_values.append(td["action_value"].numpy().copy())
        td, td_next = env.step_and_maybe_reset(td)
        nxt = td["next"]
        obs.append(nxt["observation"].numpy().copy())
        rewards.append(nxt["reward"].reshape(n).numpy().copy())
        done = nxt["done"].reshape(n).numpy()
        ended = active & done
        success[ended] = nxt["success"].reshape(n).numpy()[ended]
        truncated[ended] = nxt["truncated"].reshape(n).numpy()[ended]
        length += active
        active &= ~done
        if not active.any():
            break
        td = td_next
    landings = []
    for i in range(n):
        T = length[i]
        landings.append(
            Landing(
                task=task.name,
                observations=np.stack([o[i] for o in obs[: T + 1]]),
                actions=np.array([a[i] for a in actions[:T]]),
                thrust=np.array([f[i] for f in thrust[:T]]),
                rewards=np.array([r[i] for r in rewards[:T]]),
                q_values=np.stack([q[i] for q in q_values[:T]]) if q_values else None,
                success=bool(success[i]),
                truncated=bool(truncated[i]),
            )
        )
    return landings


def run_landings(
    run_dir: str, episodes: int = 10, seed=None, choice: str = "delivered"
) -> list[Landing]:
    """Greedy landings of a lander run's delivered policy (or the checkpoint ``choice`` names),
    on its test worlds (as `rlpipe eval`) unless ``seed`` is given."""
    cfg, env, policy = run_policy(run_dir, num_envs=episodes, seed=seed, choice=choice)
    try:
        if cfg.env.name != "lander":
            raise RlpipeError(f"run {run_dir!r} is not a lander run (env {cfg.env.name!r})")
        return record_landings(env, policy)
    finally:
        env.close()
