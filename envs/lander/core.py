"""The batched lander simulator shared by the TorchRL and the Gymnasium env (numpy in, numpy out).

:class:`LanderBatch` ties a task (rewards, ends) to :class:`~.physics.LanderPhysics` (MuJoCo) and
adds what neither owns: one seeded ``np.random.Generator`` per lander, the engines' random
dispersion, Gymnasium's wind and turbulence, fuel accounting and the time limit. Lander ``i`` of a
batch seeded ``s`` draws everything from ``default_rng(s + i)``, so it replays exactly like a
single lander seeded ``s + i``. Stepping is vectorized; only resets loop over the landers reset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .physics import LanderPhysics
from .task_base import Commands, LanderState, LanderTask
from .tasks import LANDER_TASKS

#: Box2D's dispersion: the main impulse's length varies by +-50 % (4 +- 2 px lever of 4 px) and
#: it tilts sideways by up to 1/4 of it (about 14 deg); the side impulses vary by +-25 %.
MAIN_DISPERSION = 0.5
MAIN_LATERAL_DISPERSION = 0.25
SIDE_DISPERSION = 0.25
#: Gymnasium's wind: tanh(sin(2 k t) + sin(pi k t)) with k = 0.01, t a step counter started at a
#: random integer in [-9999, 9999).
WIND_FREQUENCY = 0.01
WIND_START_RANGE = 9999


@dataclass
class StepResult:
    """One step of N landers: arrays with a leading batch dimension."""

    observation: np.ndarray  # (N, obs_dim) float32
    reward: np.ndarray  # (N,) float32, the sum of the components
    components: dict[str, np.ndarray]  # name -> (N,) float32
    terminated: np.ndarray  # (N,) bool
    truncated: np.ndarray  # (N,) bool
    success: np.ndarray  # (N,) bool
    fuel_used: np.ndarray  # (N,) float32, seconds of full main-engine burn this episode


def make_task(task: str, num_envs: int, continuous: bool, **options: object) -> LanderTask:
    """Instantiate the task named ``task`` (ValueError naming the choices if unknown)."""
    if task not in LANDER_TASKS:
        raise ValueError(f"task={task!r} is not allowed: expected one of {', '.join(LANDER_TASKS)}")
    return LANDER_TASKS[task](num_envs, continuous, **options)


class LanderBatch:
    """N landers of one task, stepped together. See :class:`~.env.LanderEnv` for the semantics."""

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "land",
        continuous: bool = False,
        seed: int | None = None,
        num_threads: int | None = None,
        **options: object,
    ) -> None:
        self.task = make_task(task, num_envs, continuous, **options)
        self.num_envs = n = num_envs
        self.physics = LanderPhysics(n, self.task.control_dt, self.task.gravity, num_threads)
        self.physics.configure(**self.task.bind(self.physics.total_mass))
        self._ctrl = np.zeros((n, self.physics.nu))
        self._act = self.physics.actuator
        self._noise = np.zeros((n, self.task.max_steps, 2))
        self._wind_step = np.zeros((n, 2), dtype=np.int64)
        self._legs_down = np.zeros(n, dtype=bool)
        self.steps = np.zeros(n, dtype=np.int64)
        self.fuel_used = np.zeros(n)
        self.observation = np.zeros((n, self.task.observation_dim), dtype=np.float32)
        self.last_commands = Commands(np.zeros(n), np.zeros(n), np.zeros(n))
        self._rngs: list[np.random.Generator] = []
        self.seed(seed)

    # ------------------------------------------------------------------ seeding and resets
    def seed(self, seed: int | None) -> int:
        """Seed lander ``i`` with ``seed + i`` (a fresh random base seed for ``None``)."""
        if seed is None:
            seed = int(np.random.SeedSequence().generate_state(1)[0])
        self.base_seed = int(seed)
        self._rngs = [np.random.default_rng(self.base_seed + i) for i in range(self.num_envs)]
        return self.base_seed

    def reset(self, index: np.ndarray | None = None) -> np.ndarray:
        """Start new episodes for landers ``index`` (all by default); the batch's observations."""
        index = np.arange(self.num_envs) if index is None else np.asarray(index, dtype=np.int64)
        if index.size == 0:
            return self.observation
        task, physics = self.task, self.physics
        for i in index:
            rng = self._rngs[i]
            qpos, qvel, heights = task.draw_start(rng)
            physics.set_terrain(i, heights)
            physics.set_state(i, qpos, qvel)
            if task.enable_wind:
                self._wind_step[i] = rng.integers(-WIND_START_RANGE, WIND_START_RANGE, size=2)
            if task.engine_dispersion:
                self._noise[i] = rng.uniform(-1.0, 1.0, size=(task.max_steps, 2))
        self.steps[index] = 0
        self.fuel_used[index] = 0.0
        self._legs_down[index] = False
        velocity = physics.qvel[:, :2]
        state = self._state(velocity, np.zeros(self.num_envs, dtype=bool), legs=None)
        # A new array: the previous one may still be held by the caller (e.g. as a tensor).
        self.observation = self.observation.copy()
        self.observation[index] = task.start(index, state.subset(index))
        for field in (self.last_commands.main, self.last_commands.side, self.last_commands.rate):
            field[index] = 0.0
        return self.observation

    # ------------------------------------------------------------------ stepping
    def step(self, action: np.ndarray) -> StepResult:
        """Advance all landers one control step with ``action`` (validated by the task)."""
        task, act, ctrl = self.task, self._act, self._ctrl
        commands = task.commands(action)
        main, side = commands.main, commands.side
        left, right = np.maximum(-side, 0.0), np.maximum(side, 0.0)
        if task.engine_dispersion:
            noise = self._noise[
                np.arange(self.num_envs), np.minimum(self.steps, task.max_steps - 1)
            ]
            ctrl[:, act["main_engine"]] = main * (1.0 + MAIN_DISPERSION * noise[:, 0])
            ctrl[:, act["main_engine_lateral"]] = main * MAIN_LATERAL_DISPERSION * noise[:, 1]
            side_factor = 1.0 + SIDE_DISPERSION * noise[:, 1]
            ctrl[:, act["left_engine"]] = left * side_factor
            ctrl[:, act["right_engine"]] = right * side_factor
        else:
            ctrl[:, act["main_engine"]] = main
            ctrl[:, act["left_engine"]] = left
            ctrl[:, act["right_engine"]] = right
        ctrl[:, act["attitude"]] = commands.rate
        if task.enable_wind:
            self._apply_wind(ctrl)

        velocity = self.physics.qvel[:, :2].copy()
        contacts = self.physics.step(ctrl)
        self.steps += 1
        at_time_limit = self.steps >= task.max_steps
        state = self._state(velocity, contacts.hull, (contacts.left_leg, contacts.right_leg))
        self._legs_down = contacts.left_leg | contacts.right_leg
        observation, outcome = task.step(state, commands, at_time_limit)

        self.fuel_used += task.fuel_rate(commands) * task.control_dt
        terminated = outcome.terminated
        if task.fuel_capacity is not None:
            terminated = terminated | (self.fuel_used >= task.fuel_capacity)
        truncated = at_time_limit & ~terminated
        self.observation = observation
        self.last_commands = commands
        reward = np.sum(list(outcome.components.values()), axis=0, dtype=np.float64)
        return StepResult(
            observation=observation,
            reward=reward.astype(np.float32),
            components=outcome.components,
            terminated=terminated,
            truncated=truncated,
            success=outcome.success,
            fuel_used=self.fuel_used.astype(np.float32),
        )

    def _apply_wind(self, ctrl: np.ndarray) -> None:
        """Gymnasium's wind force and turbulence torque, only while no leg touches the ground."""
        task = self.task
        airborne = ~self._legs_down
        phase = self._wind_step.astype(np.float64)
        magnitude = np.tanh(
            np.sin(2 * WIND_FREQUENCY * phase) + np.sin(np.pi * WIND_FREQUENCY * phase)
        )
        ctrl[:, self._act["wind"]] = np.where(airborne, magnitude[:, 0] * task.wind_power, 0.0)
        torque = magnitude[:, 1] * task.turbulence_power
        ctrl[:, self._act["turbulence"]] = np.where(airborne, torque, 0.0)
        self._wind_step += airborne[:, None]

    def _state(
        self,
        prev_velocity: np.ndarray,
        hull: np.ndarray,
        legs: tuple[np.ndarray, np.ndarray] | None,
    ) -> LanderState:
        physics = self.physics
        qpos, qvel = physics.qpos, physics.qvel
        feet_x, feet_bottom = physics.feet()
        no_contact = np.zeros(self.num_envs, dtype=bool)
        left, right = legs if legs is not None else (no_contact, no_contact)
        return LanderState(
            x=qpos[:, 0],
            z=qpos[:, 1],
            angle=qpos[:, 2],
            vx=qvel[:, 0],
            vz=qvel[:, 1],
            omega=qvel[:, 2],
            prev_vx=prev_velocity[:, 0],
            prev_vz=prev_velocity[:, 1],
            left_contact=left,
            right_contact=right,
            hull_contact=hull,
            feet_x=feet_x,
            feet_bottom=feet_bottom,
        )

    def close(self) -> None:
        self.physics.close()
