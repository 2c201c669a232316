"""The batched lander simulator shared by the TorchRL and the Gymnasium env (numpy in, numpy out).

:class:`LanderBatch` ties a task (rewards, ends) to :class:`~.physics.LanderPhysics` (MuJoCo) and
adds what neither owns: one seeded ``np.random.Generator`` per lander, the engines' random
dispersion, Gymnasium's wind and turbulence, fuel accounting and the time limit. Lander ``i`` of a
batch seeded ``s`` draws everything from its own stream (``envs.seeding``: ``s``'s SeedSequence
spawned at ``i``), in the same order whatever the batch size, so it replays exactly like a
single lander seeded ``[member_seeds(s, n)[i]]``. Stepping is vectorized
(a few dozen numpy operations per step whatever N); only resets loop over the landers reset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..seeding import Seed, generator_states, member_generators, set_generator_states
from .geometry import LEGS
from .physics import LanderPhysics
from .task_base import (
    LEFT,
    MAIN,
    NUM_COMMANDS,
    RATE,
    RIGHT,
    VX,
    VZ,
    LanderState,
    LanderTask,
    lookup_actions,
)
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
#: Dispersion factors are drawn per lander in chunks of this many steps (at reset, then as the
#: episode reaches each chunk): cheap resets, and the same draws whatever the batch size.
DISPERSION_CHUNK = 64


@dataclass
class StepResult:
    """One step of N landers: arrays with a leading batch dimension, never modified afterwards."""

    observation: np.ndarray  # (N, obs_dim) float32
    reward: np.ndarray  # (N,) float32, the sum of the components
    components: np.ndarray  # (N, C) float32, columns in task.component_names order
    terminated: np.ndarray  # (N,) bool
    truncated: np.ndarray  # (N,) bool
    success: np.ndarray  # (N,) bool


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
        seed: Seed = None,
        num_threads: int | None = None,
        timestep: float | None = None,
        **options: object,
    ) -> None:
        self.task = make_task(task, num_envs, continuous, **options)
        self.num_envs = n = num_envs
        task = self.task
        physics = LanderPhysics(
            n, task.control_dt, task.gravity, num_threads, timestep, task.track_impacts
        )
        physics.configure(**task.bind(physics.total_mass))
        self.physics = physics
        act = physics.actuator
        self._wind_column, self._turbulence_column = act["wind"], act["turbulence"]
        # Commands (main, left, right, rate) -> actuator controls.
        self._mix = np.zeros((NUM_COMMANDS, physics.nu))
        self._mix[MAIN, act["main_engine"]] = 1.0
        # The lateral actuator carries only the dispersion: main throttle x its random factor.
        self._mix[MAIN, act["main_engine_lateral"]] = float(self.task.engine_dispersion)
        self._mix[LEFT, act["left_engine"]] = 1.0
        self._mix[RIGHT, act["right_engine"]] = 1.0
        self._mix[RATE, act["attitude"]] = 1.0
        # Discrete actions: one lookup gives the controls, the commands and the fuel of each.
        table = self.task.action_table
        self._nu = physics.nu
        self._action_rows = np.concatenate(
            [table @ self._mix, table, self.task.fuel_rate(table)[:, None] * self.task.control_dt],
            axis=1,
        )
        # Dispersion factor of each actuator: base + noise0 * scale0 + noise1 * scale1.
        self._factor_base = np.ones(physics.nu)
        self._factor_base[act["main_engine_lateral"]] = 0.0
        self._factor_scale = np.zeros((2, physics.nu))
        self._factor_scale[0, act["main_engine"]] = MAIN_DISPERSION
        self._factor_scale[1, act["main_engine_lateral"]] = MAIN_LATERAL_DISPERSION
        self._factor_scale[1, [act["left_engine"], act["right_engine"]]] = SIDE_DISPERSION
        self._factors = np.ones((n, DISPERSION_CHUNK, physics.nu))
        # The same factors as rows of one (N * CHUNK, nu) view: one take() gathers a step's.
        self._factor_rows = self._factors.reshape(n * DISPERSION_CHUNK, physics.nu)
        self._factor_offset = np.arange(n) * DISPERSION_CHUNK
        self._arange = np.arange(n)
        self._wind_step = np.zeros((n, 2), dtype=np.int64)
        self._legs_down = np.zeros(n, dtype=bool)
        self.steps = np.zeros(n, dtype=np.int64)
        self.fuel_used = np.zeros(n)
        self.observation = np.zeros((n, self.task.observation_dim), dtype=np.float32)
        self.last_commands = np.zeros((n, NUM_COMMANDS))
        self._rngs: list[np.random.Generator] = []
        self.seed(seed)

    # ------------------------------------------------------------------ seeding and resets
    def seed(self, seed: Seed) -> None:
        """Give lander ``i`` the stream ``i`` of ``seed`` (envs.seeding; None: fresh entropy)."""
        self._rngs = member_generators(seed, self.num_envs)

    def generator_states(self) -> list[dict]:
        """Each lander's generator state: a checkpoint keeps them, so that a resumed run draws
        the episodes that come next instead of replaying the first ones."""
        return generator_states(self._rngs)

    def set_generator_states(self, states: list[dict]) -> None:
        set_generator_states(self._rngs, states)

    def reset(self, index: np.ndarray | None = None) -> np.ndarray:
        """Start new episodes for landers ``index`` (all by default); the batch's observations."""
        index = self._arange if index is None else np.asarray(index, dtype=np.int64)
        if index.size == 0:
            return self.observation
        task, physics = self.task, self.physics
        k = index.size
        qpos, qvel = np.empty((k, physics.nq)), np.empty((k, physics.nv))
        heights = np.empty((k, physics.terrain_vertices))
        noise = np.empty((k, DISPERSION_CHUNK, 2))
        pushes = []
        # Each lander's draws, in a fixed order: start state and terrain, start push, wind,
        # dispersion.
        for row, i in enumerate(index):
            rng = self._rngs[i]
            qpos[row], qvel[row], heights[row] = task.draw_start(rng)
            push = task.draw_push(rng)
            if push is not None:
                pushes.append(push)
            if task.enable_wind:
                self._wind_step[i] = rng.integers(-WIND_START_RANGE, WIND_START_RANGE, size=2)
            if task.engine_dispersion:
                noise[row] = rng.uniform(-1.0, 1.0, size=(DISPERSION_CHUNK, 2))
        if task.engine_dispersion:
            self._factors[index] = self._factor_base + noise @ self._factor_scale
        qpos[:, LEGS] = physics.leg_rest  # the legs start on their stops
        physics.set_state(index, qpos, qvel)
        physics.set_terrain(index, heights)
        if pushes:  # the task's first step, before the first observation (all or none push)
            physics.push(index, np.array(pushes))
            q = physics.q[index]
        else:
            q = np.concatenate([qpos, qvel], axis=1)
        self.steps[index] = 0
        self.fuel_used[index] = 0.0
        self._legs_down[index] = False
        self.last_commands[index] = 0.0
        no_contact = np.zeros((k, 2), dtype=bool)
        state = LanderState(q, q[:, [VX, VZ]], no_contact, no_contact[:, 0], physics.geometry)
        # A new array: the previous one may still be held by the caller (e.g. as a tensor).
        self.observation = self.observation.copy()
        self.observation[index] = task.start(index, state)
        return self.observation

    def _draw_factors(self, i: int) -> None:
        """The next chunk of lander ``i``'s dispersion factors."""
        noise = self._rngs[i].uniform(-1.0, 1.0, size=(DISPERSION_CHUNK, 2))
        self._factors[i] = self._factor_base + noise @ self._factor_scale

    # ------------------------------------------------------------------ stepping
    def step(self, action: np.ndarray) -> StepResult:
        """Advance all landers one control step with ``action`` (validated; ValueError if bad)."""
        task, physics, nu = self.task, self.physics, self._nu
        action = task.check_action(action)
        if task.continuous:
            commands = task.commands(action)
            ctrl = commands @ self._mix
            fuel = task.fuel_rate(commands) * task.control_dt
        else:
            rows = lookup_actions(self._action_rows, action)
            ctrl, commands, fuel = rows[:, :nu], rows[:, nu : nu + NUM_COMMANDS], rows[:, -1]
        if task.enable_wind:
            ctrl = ctrl.copy()
            self._apply_wind(ctrl)
        if task.engine_dispersion:
            row = self.steps % DISPERSION_CHUNK
            if np.count_nonzero(row) < self.num_envs:  # some lander starts a new chunk
                for i in np.flatnonzero((row == 0) & (self.steps > 0)):
                    self._draw_factors(i)
            ctrl = ctrl * self._factor_rows.take(self._factor_offset + row, axis=0)

        legs, hull = physics.step(ctrl)
        self.steps += 1
        at_time_limit = self.steps >= task.max_steps
        if task.enable_wind:
            self._legs_down = legs[:, 0] | legs[:, 1]
        state = LanderState(physics.q, physics.previous_velocity, legs, hull, physics.geometry)
        impacts = physics.impacts
        if impacts is not None:
            state.touched = impacts.touched
            state.impact = LanderState(
                impacts.q, physics.previous_velocity, impacts.legs, impacts.hull, physics.geometry
            )
        observation, outcome = task.step(state, commands, at_time_limit)

        self.fuel_used += fuel
        terminated = outcome.terminated
        if task.fuel_capacity is not None:
            terminated = terminated | (self.fuel_used >= task.fuel_capacity)
        outcome_components = getattr(task, "outcome_components", None)
        if outcome_components is not None:
            outcome_components(outcome.components, terminated | at_time_limit, outcome.success)
        self.observation = observation
        self.last_commands = commands
        truncated = at_time_limit & ~terminated
        # Which ends the learner sees as truncations (it bootstraps from their last observation):
        # the time limit's by default; the paper's tasks read it from truncated_ends.
        if task.truncated_ends == "none":
            terminated, truncated = terminated | truncated, np.zeros_like(truncated)
        elif task.truncated_ends == "all":
            terminated, truncated = np.zeros_like(terminated), terminated | truncated
        # A row-wise reduction, not a matmul (whose rounding may depend on the batch size):
        # lander i gets bit for bit the reward it gets alone (tested).
        return StepResult(
            observation=observation,
            reward=np.add.reduce(outcome.components, axis=1),
            components=outcome.components,
            terminated=terminated,
            truncated=truncated,
            success=outcome.success,
        )

    def actuator_controls(self, action: np.ndarray) -> np.ndarray:
        """Nominal actuator controls (..., nu) of discrete actions (no dispersion, no wind)."""
        return self._action_rows[action][..., : self._nu]

    def _apply_wind(self, ctrl: np.ndarray) -> None:
        """Gymnasium's wind force and turbulence torque, only while no leg touches the ground."""
        airborne = ~self._legs_down
        phase = self._wind_step * WIND_FREQUENCY
        magnitude = np.tanh(np.sin(2 * phase) + np.sin(np.pi * phase)) * airborne[:, None]
        ctrl[:, self._wind_column] = magnitude[:, 0] * self.task.wind_power
        ctrl[:, self._turbulence_column] = magnitude[:, 1] * self.task.turbulence_power
        self._wind_step += airborne[:, None]

    def close(self) -> None:
        self.physics.close()
