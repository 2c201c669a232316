"""What the student paper's two tasks share ("Learning Control Policies of Lunar Lander with
Reinforced Signal"): scene, actions, inputs.

The paper's lander lives in a 500 x 500 px scene with gravity 50 px/s^2, runs at 20 fps, turns
at most 10 deg/s and accelerates at most 100 px/s^2, with six actions (neutral, accelerate, left,
right, left+accelerate, right+accelerate). The scene maps onto the model's 20 units of width, so
1 px = :data:`UNITS_PER_PX` = 0.04 unit: gravity is 2 units/s^2, the main engine gives the lander
4 units/s^2 (thrust-to-weight 2) and the paper's x (px) is ``(x + 10) / 0.04``, its y the height
above the flat ground ``z / 0.04``. Left and right turn the lander through the attitude servo of
lander.xml at +-10 deg/s (the paper's rotation limit); releasing them holds the attitude.

Heading: the paper's theta is measured from the horizontal, so upright is theta = 90 deg and its
reward term 3 sin(theta) is largest upright. Its success test prints "cos theta <= 0.2", read by
default as |cos theta| <= 0.2 with sin theta > 0: within 11.5 deg of upright, not upside down.
That and every other point the paper leaves open is a task option (:mod:`.paper_readings`,
docs/paper_readings.md).

Touchdown: the physics tracks each step's first ground contact (``track_impacts``), so that a
touchdown is any part touching in any physics step, judged on the state just before it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import options as opt
from . import paper_readings as readings
from . import terrain
from .task_base import MAIN, NUM_COMMANDS, RATE, SIDE_FUEL_RATIO, LanderState, LanderTask

SCENE_PX = 500.0
UNITS_PER_PX = terrain.SCENE_WIDTH / SCENE_PX
PAPER_FPS = 20
GRAVITY_PX = -50.0  # px/s^2
THRUST_ACCELERATION_PX = 100.0  # px/s^2
#: Allowed gravity: (-100, 0) px/s^2, so that the main engine can still lift the lander.
GRAVITY_LIMIT_PX = -THRUST_ACCELERATION_PX
ROTATION_RATE_LIMIT = np.deg2rad(10.0)  # rad/s
SUCCESS_SPEED_PX = 30.0  # px/s, on each of |vx| and |vy|
HEADING_COS_LIMIT = 0.2
#: Log guards (the log_floor option's default): distances under 1 px and speeds under 1 px/s
#: count as 1 (log(1/1) = 0).
LOG_FLOOR_PX = 1.0
#: The paper's weights: 0.5 log(1/dist) + 3 sin(theta) + log(1/|vy|).
DISTANCE_WEIGHT = 0.5
HEADING_WEIGHT = 3.0
#: Stable control's k = max{x, y, x', y'} / 10 - 25, with x' = 500 - x and y' = 500 - y (px):
#: 0 at the centre, 25 at an edge.
BOUNDARY_DIVISOR = 10.0
BOUNDARY_OFFSET = SCENE_PX / 2 / BOUNDARY_DIVISOR
#: Observation scales: speeds (px/s) and accelerations (px/s^2) by 100, the turn rate by its limit,
#: positions and distances by the scene size.
SPEED_SCALE = 100.0
ACCELERATION_SCALE = THRUST_ACCELERATION_PX
#: Attitude servo: gain (N m s/rad, a 0.04 s time constant on the hull's inertia) and torque
#: bound (N m).
ATTITUDE_GAIN = 20.0
ATTITUDE_TORQUE = 8.0
#: The paper's disturbances are Gymnasium's scaled by the gravity ratio 2 / 10.
PAPER_WIND_POWER = 3.0
PAPER_TURBULENCE_POWER = 0.3
#: Starting states (the start_* options' defaults): (low, high) positions in px, the largest
#: |vx|, |vy| in px/s (half of it for stable control), tilt in deg, turn rate in deg/s.
DIRECT_START_X = (100.0, 400.0)
DIRECT_START_Y = (350.0, 450.0)
STABLE_START_X = (225.0, 275.0)
STABLE_START_Y = (225.0, 275.0)
START_SPEED = 20.0
START_TILT_DEG = 5.0
START_SPIN_DEG = 0.0
#: The reading options both tasks share, at rlpipe's readings (see paper_readings).
READING_DEFAULTS = {
    "start_speed": START_SPEED,
    "start_tilt": START_TILT_DEG,
    "start_spin": START_SPIN_DEG,
    "heading_test": "upright",
    "speed_test": "absolute",
    "truncated_ends": "time_limit",
    "log_floor": LOG_FLOOR_PX,
    "speed_unit": "px/s",
}
#: Bounds of the observation entries (for Gymnasium's Box): 1000 px/s, 10^4 px/s^2 (touchdown
#: jolts), 100 times the turn-rate limit (tumbling after a contact), the unit heading vector, and
#: twice the scene for positions (a terminal step can end a little outside it).
OBSERVATION_BOUND = np.array([10, 10, 100, 100, 100, 1, 1, 2, 2, 2, 2], dtype=np.float32)
PAPER_OBSERVATIONS = (
    "vx",
    "vy",
    "ax",
    "ay",
    "angular_velocity",
    "cos_heading",
    "sin_heading",
    "x",
    "y",
    "x_to_right",
    "y_to_top",
)


MAX_OUTCOME_REWARD = 1000.0
"""Upper bound of the outcome_reward option."""
MAX_TIME_PENALTY = 100.0
"""Upper bound of the time_penalty option (per control step)."""
EXTRA_COMPONENTS = 2
"""The last two components, "time" and "outcome" (rlpipe's options, 0 by default)."""


class PaperTask(LanderTask):
    """Shared by the paper's tasks: actions, scene mapping, observation, delta rewards."""

    control_dt = 1.0 / PAPER_FPS
    observation_dim = len(PAPER_OBSERVATIONS)
    observation_names = PAPER_OBSERVATIONS
    uneven_terrain = False
    engine_dispersion = False
    action_names = ("neutral", "accelerate", "left", "right", "left_accelerate", "right_accelerate")
    #: Discrete action -> commands (main, left engine, right engine, turn rate): left turns
    #: counter-clockwise at the rate limit, right clockwise; the side engines stay off.
    action_table = np.array(
        [
            [main, 0.0, 0.0, turn * ROTATION_RATE_LIMIT]
            for main, turn in ((0, 0), (1, 0), (0, 1), (0, -1), (1, 1), (1, -1))
        ]
    )
    track_impacts = True
    paper_components = 3
    """The paper's own reward terms: the first components; then any of the task's own, then
    "time" and "outcome"."""

    def _check_gravity(self, value: Any) -> float:
        self.gravity_px = opt.check_real(
            "gravity", value, GRAVITY_LIMIT_PX, 0.0, open_low=True, open_high=True
        )
        return self.gravity_px * UNITS_PER_PX

    def _configure(self, values: dict[str, Any]) -> None:
        self.delta_reward = opt.check_bool("delta_reward", values["delta_reward"])
        self.outcome_reward = opt.check_real(
            "outcome_reward", values["outcome_reward"], 0.0, MAX_OUTCOME_REWARD
        )
        self.time_penalty = opt.check_real(
            "time_penalty", values["time_penalty"], 0.0, MAX_TIME_PENALTY
        )
        self.readings = readings.check(values)
        for name in readings.NAMES:  # the options property reads them as attributes
            setattr(self, name, getattr(self.readings, name))
        self._previous = np.zeros((self.num_envs, self.paper_components))
        self.total_mass = 0.0

    @property
    def options(self) -> dict[str, Any]:
        values = super().options
        values["gravity"] = self.gravity_px
        return values

    def _continuous_commands(self, action: np.ndarray) -> np.ndarray:
        # a0 > 0: throttle a0 (0..100 px/s^2); a1 > 0 turns right (clockwise) like land's a1.
        commands = np.zeros((self.num_envs, NUM_COMMANDS))
        commands[:, MAIN] = np.clip(action[:, 0], 0.0, 1.0)
        commands[:, RATE] = -action[:, 1] * ROTATION_RATE_LIMIT
        return commands

    def fuel_rate(self, commands: np.ndarray) -> np.ndarray:
        turning = np.abs(commands[:, RATE]) / ROTATION_RATE_LIMIT
        return commands[:, MAIN] + SIDE_FUEL_RATIO * turning

    def bind(self, total_mass: float) -> dict[str, float]:
        self.total_mass = total_mass
        return {
            "main_force": total_mass * THRUST_ACCELERATION_PX * UNITS_PER_PX,
            "attitude_gain": ATTITUDE_GAIN,
            "attitude_torque": ATTITUDE_TORQUE,
        }

    def draw_start(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        start = self.readings
        x_px = rng.uniform(*start.start_x)
        y_px = rng.uniform(*start.start_y)
        v_px = rng.uniform(-start.start_speed, start.start_speed, size=2)
        tilt = np.deg2rad(rng.uniform(-start.start_tilt, start.start_tilt))
        qpos = np.array([x_px * UNITS_PER_PX - terrain.SCENE_WIDTH / 2, y_px * UNITS_PER_PX, tilt])
        qvel = np.zeros(5)
        qvel[:2] = v_px * UNITS_PER_PX
        if start.start_spin:  # drawn only when asked for: the default draws stay as they were
            qvel[2] = np.deg2rad(rng.uniform(-start.start_spin, start.start_spin))
        return np.concatenate([qpos, np.zeros(2)]), qvel, terrain.flat_heights()

    # ------------------------------------------------------------ paper quantities
    @staticmethod
    def scene_position(state: LanderState) -> tuple[np.ndarray, np.ndarray]:
        """The hull's (x, y) in the paper's px: x from the left edge, y above the ground."""
        x_px = (state.qpos[:, 0] + terrain.SCENE_WIDTH / 2) / UNITS_PER_PX
        return x_px, state.qpos[:, 1] / UNITS_PER_PX

    @staticmethod
    def heading(state: LanderState) -> tuple[np.ndarray, np.ndarray]:
        """(cos theta, sin theta) of the heading theta = 90 deg + tilt, from the horizontal."""
        return -np.sin(state.qpos[:, 2]), np.cos(state.qpos[:, 2])

    def heading_ok(self, cos_heading: np.ndarray, sin_heading: np.ndarray) -> np.ndarray:
        """The paper's heading test, as the heading_test option reads it."""
        return readings.heading_ok(self.heading_test, HEADING_COS_LIMIT, cos_heading, sin_heading)

    def speed_term(self, state: LanderState) -> np.ndarray:
        """The reward's log(1/V_y): the vertical speed in ``speed_unit``, floored."""
        vy_px = state.qvel[:, 1] / UNITS_PER_PX
        return log_inverse(vy_px * readings.SPEED_UNITS[self.speed_unit], self.log_floor)

    def speed_ok(self, state: LanderState) -> np.ndarray:
        """The paper's speed test (|vx|, |vy| <= 30 px/s by default, see speed_test)."""
        velocity_px = state.qvel[:, :2] / UNITS_PER_PX
        return readings.speed_ok(self.speed_test, SUCCESS_SPEED_PX, velocity_px)

    def observe(self, state: LanderState, free_fall: bool = False) -> np.ndarray:
        """The paper's inputs, normalized (see the module docstring and PAPER_OBSERVATIONS)."""
        x_px, y_px = self.scene_position(state)
        cos_h, sin_h = self.heading(state)
        obs = np.empty((state.qpos.shape[0], self.observation_dim), dtype=np.float32)
        velocity = state.qvel[:, :2]
        obs[:, 0:2] = velocity / (UNITS_PER_PX * SPEED_SCALE)
        if free_fall:  # a new episode: no thrust yet, the lander accelerates at gravity
            obs[:, 2] = 0.0
            obs[:, 3] = self.gravity_px / ACCELERATION_SCALE
        else:  # mean acceleration over the last step
            scale = 1.0 / (self.control_dt * UNITS_PER_PX * ACCELERATION_SCALE)
            obs[:, 2:4] = (velocity - state.prev_velocity) * scale
        obs[:, 4] = state.qvel[:, 2] / ROTATION_RATE_LIMIT
        obs[:, 5] = cos_h
        obs[:, 6] = sin_h
        obs[:, 7] = x_px / SCENE_PX
        obs[:, 8] = y_px / SCENE_PX
        obs[:, 9] = (SCENE_PX - x_px) / SCENE_PX
        obs[:, 10] = (SCENE_PX - y_px) / SCENE_PX
        return obs

    def paper_reward(self, state: LanderState) -> np.ndarray:
        """The paper's R(s) per term, (N, paper_components) float64."""
        raise NotImplementedError

    def start(self, index: np.ndarray, state: LanderState) -> np.ndarray:
        self._previous[index] = self.paper_reward(state)
        return self.observe(state, free_fall=True)

    def _components(self, state: LanderState) -> np.ndarray:
        reward = self.paper_reward(state)
        value = reward - self._previous if self.delta_reward else reward
        self._previous = reward
        # "time": -time_penalty every step (rlpipe's option: waiting costs, so that a policy
        # cannot put off a failure by hovering until the time limit). The last column,
        # "outcome", is filled by the batch once it knows how the episode ends (a fuel-out is
        # decided there): see outcome_components.
        extra = np.zeros((len(value), len(self.component_names) - self.paper_components))
        extra[:, -EXTRA_COMPONENTS] = -self.time_penalty
        return np.concatenate([value, extra], axis=1).astype(np.float32)

    def outcome_components(
        self, components: np.ndarray, ended: np.ndarray, success: np.ndarray
    ) -> None:
        """+outcome_reward on a successful episode's last step, -outcome_reward on a failed
        one's (rlpipe's option; the paper's reward has no such term, 0 by default)."""
        if self.outcome_reward:
            components[:, -1] = np.where(
                ended, np.where(success, self.outcome_reward, -self.outcome_reward), 0.0
            )

    def observation_bounds(self) -> np.ndarray:
        return OBSERVATION_BOUND


def log_inverse(value: np.ndarray, floor: float) -> np.ndarray:
    """log(1 / value) guarded against log(0): values under ``floor`` count as ``floor``."""
    return -np.log(np.maximum(np.abs(value), floor))
