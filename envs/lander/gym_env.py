"""The lander as a Gymnasium env: one lander, the same physics and task code as LanderEnv."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .core import LanderBatch
from .render import LanderRenderer, make_renderer


class LanderGymEnv(gym.Env):
    """One MuJoCo lunar lander as a ``gymnasium.Env`` (Stable-Baselines3 ready).

    ## Description
    The single-lander face of :class:`~.env.LanderEnv`: same MJCF, physics, tasks, rewards and
    seeding (``reset(seed=s)`` gives the episode of lander 0 of a ``LanderEnv`` seeded ``s``).
    Registered as ``rlpipe/Lander-v0`` (land), ``rlpipe/LanderContinuous-v0``,
    ``rlpipe/LanderDirect-v0`` (direct_landing) and ``rlpipe/LanderStable-v0`` (stable_control).

    ## Action Space
    ``Discrete(4)`` for land (nothing, left, main, right), ``Discrete(6)`` for the paper's tasks
    (neutral, accelerate, left, right, left+accelerate, right+accelerate); ``Box(-1, 1, (2,))``
    with ``continuous=True``. Invalid actions raise ``ValueError``.

    ## Observation Space
    ``Box`` of 8 (land, Gymnasium's bounds) or 11 (paper) float32 entries; see the task classes.

    ## Rewards
    As the task defines them; ``info["reward_components"]`` (name -> float) sums to the reward.

    ## Starting State
    Drawn from the env's seeded generator (see the task classes).

    ## Episode End
    ``terminated`` as the task defines it; ``truncated`` at ``max_steps`` (inside the env, so the
    registrations add no TimeLimit). ``info["success"]`` (bool) marks a successful ending and
    ``info["fuel_used"]`` the fuel burnt so far.

    ## Arguments
    ``task`` ("land"), ``continuous`` (False; also the attribute ``continuous``, which
    Gymnasium's ``heuristic(env, s)`` reads), ``render_mode`` (None or "rgb_array"),
    ``max_steps`` (None: the task's default), and the task's options (``gravity``,
    ``enable_wind``, ``wind_power``, ``turbulence_power``, ``fuel_capacity``; for the paper's
    tasks also ``delta_reward`` and the readings of docs/paper_readings.md).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        task: str = "land",
        continuous: bool = False,
        render_mode: str | None = None,
        max_steps: int | None = None,
        **options: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode={render_mode!r} is not allowed: expected None or 'rgb_array'"
            )
        if max_steps is not None:
            options["max_steps"] = max_steps
        self.batch = LanderBatch(1, task, continuous, seed=None, num_threads=0, **options)
        lander_task = self.batch.task
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / lander_task.control_dt)}
        bound = lander_task.observation_bounds()
        self.observation_space = spaces.Box(-bound, bound, dtype=np.float32)
        if continuous:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(lander_task.num_actions)
        self.continuous = continuous
        self._renderer: LanderRenderer | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.batch.seed(seed)
        observation = self.batch.reset()
        return observation[0].copy(), {"success": False, "fuel_used": 0.0}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        array = np.asarray(action)
        if not self.continuous and array.size == 1:
            array = array.reshape(())
        result = self.batch.step(array[None])
        names = self.batch.task.component_names
        info = {
            "reward_components": dict(zip(names, result.components[0].tolist())),
            "success": bool(result.success[0]),
            "fuel_used": float(self.batch.fuel_used[0]),
        }
        return (
            result.observation[0].copy(),
            float(result.reward[0]),
            bool(result.terminated[0]),
            bool(result.truncated[0]),
            info,
        )

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() needs render_mode='rgb_array'")
            return None
        if self._renderer is None:
            self._renderer = make_renderer(self.batch)
        return self._renderer.render(0, self.batch.last_commands)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.batch.close()
