"""The walker as a Gymnasium env: one walker, the same physics and task code as WalkerEnv."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .abstraction import NUM_STATES
from .core import WalkerBatch
from .render import WalkerRenderer
from .task import CONTROL_DT


class WalkerGymEnv(gym.Env):
    """One MuJoCo Cartoon Walker as a ``gymnasium.Env`` (Stable-Baselines3 ready).

    ## Description
    The single-walker face of :class:`~.env.WalkerEnv`: same MJCF, physics, task, rewards and
    seeding (``reset(seed=s)`` gives the episode of walker 0 of a ``WalkerEnv`` seeded ``s``).
    Registered as ``rlpipe/Walker-v0`` (the lecture's 4 discrete actions) and
    ``rlpipe/WalkerContinuous-v0`` (the four joint targets).

    ## Action Space
    ``Discrete(4)``: 0 right leg up/down, 1 right back/forward, 2 left up/down, 3 left
    back/forward (each toggles one joint target); ``Box(-1, 1, (4,))`` with ``continuous=True``
    (right lift, right hip, left lift, left hip targets). Invalid actions raise ``ValueError``.

    ## Observation Space
    ``Box`` of 19 float32 (``observation="joints"``, see :class:`~.task.WalkTask`) or
    ``Discrete(16)``, the legs' 16-state index (``observation="index"``).

    ## Rewards
    ``progress`` (56 per metre forward) + ``fall`` (-10); ``info["reward_components"]``
    (name -> float) sums to the reward.

    ## Starting State
    Drawn from the env's seeded generator (start pose, ground friction, body masses).

    ## Episode End
    ``terminated`` on a fall; ``truncated`` at ``max_steps`` (100; inside the env, so the
    registrations add no TimeLimit). ``info["state"]`` is the legs' 16-state index and
    ``info["x"]`` the torso's forward position (m).

    ## Arguments
    ``continuous`` (False), ``observation`` ("joints"), ``render_mode`` (None or "rgb_array"),
    ``max_steps`` (None: 100), and the task's options ``start_state`` and ``vary_physics``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1.0 / CONTROL_DT)}

    def __init__(
        self,
        continuous: bool = False,
        observation: str = "joints",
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
        self.batch = WalkerBatch(1, continuous, observation, seed=None, num_threads=0, **options)
        task = self.batch.task
        self.render_mode = render_mode
        if observation == "index":
            self.observation_space = spaces.Discrete(NUM_STATES)
        else:
            bound = task.observation_bounds()
            self.observation_space = spaces.Box(-bound, bound, dtype=np.float32)
        if continuous:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(task.num_actions)
        self._continuous = continuous
        self._index = observation == "index"
        self._renderer: WalkerRenderer | None = None

    def _observation(self, observation: np.ndarray) -> Any:
        return int(observation[0]) if self._index else observation[0].copy()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.batch.seed(seed)
        observation = self.batch.reset()
        info = {"state": int(self.batch.state[0]), "x": float(self.batch.torso_x[0])}
        return self._observation(observation), info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        array = np.asarray(action)
        if not self._continuous and array.size == 1:
            array = array.reshape(())
        result = self.batch.step(array[None])
        names = self.batch.task.component_names
        info = {
            "reward_components": dict(zip(names, result.components[0].tolist())),
            "state": int(result.state[0]),
            "x": float(self.batch.torso_x[0]),
        }
        return (
            self._observation(result.observation),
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
            self._renderer = WalkerRenderer(self.batch.physics)
        return self._renderer.render(0)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.batch.close()
