"""The paper's ``direct_landing`` task (see :mod:`.paper` for the scene and its mapping)."""

from __future__ import annotations

import numpy as np

from .paper import (
    DIRECT_START_X,
    DIRECT_START_Y,
    DISTANCE_WEIGHT,
    GRAVITY_PX,
    HEADING_WEIGHT,
    MIN_DISTANCE_PX,
    MIN_SPEED_PX,
    PAPER_TURBULENCE_POWER,
    PAPER_WIND_POWER,
    SCENE_PX,
    START_SPEED,
    SUCCESS_SPEED_PX,
    UNITS_PER_PX,
    PaperTask,
    log_inverse,
)
from .task_base import LanderState, Outcome


class DirectLandingTask(PaperTask):
    """The paper's direct landing: come down softly, upright, on the flat ground.

    ## Description
    The paper's first task, in its 500 x 500 px scene (1 px = 0.04 unit, gravity 50 px/s^2,
    20 fps): from a stable start high in the scene, touch the flat ground slowly and upright.

    ## Action Space
    ``Discrete(6)``: 0 neutral, 1 accelerate (main engine, 100 px/s^2), 2 left (turn
    counter-clockwise at 10 deg/s), 3 right (clockwise), 4 left+accelerate, 5 right+accelerate.
    With ``continuous=True``, ``Box(-1, 1, (2,))``: main throttle ``max(a0, 0)`` and turn rate
    ``-a1 * 10 deg/s`` (a1 > 0 turns right, as in ``land``).

    ## Observation Space
    11 floats, the paper's inputs: vx, vy (px/s / 100), ax, ay (px/s^2 / 100, the mean over the last
    step; gravity at the start), angular velocity / (10 deg/s), cos theta, sin theta (heading from
    the horizontal, upright = 90 deg), x, y, x' = 500 - x, y' = 500 - y (px / 500; y is the hull's
    height above the ground).

    ## Rewards
    The paper's R = 0.5 log(1/dist) + 3 sin(theta) + log(1/|vy|) as components ``distance``
    (dist: height of the feet above the ground, px), ``heading`` and ``vertical_speed`` (px/s);
    distances under 1 px and speeds under 1 px/s count as 1. With ``delta_reward=True`` each
    component is R_t - R_(t-1) (the paper's "delta of rewards"). Two components are rlpipe's
    options, not the paper's, and 0 by default: ``time``, -time_penalty every step (so that
    hovering until the time limit cannot put off a failure), and ``outcome``, +outcome_reward on
    the last step of a successful episode, -outcome_reward on the last step of a failed one.

    ## Starting State
    x in [100, 400] px, y in [350, 450] px, |vx|, |vy| <= 20 px/s, tilt within 5 deg, not turning
    (the paper's "more stable initial state").

    ## Episode End
    Terminated at touchdown (a leg or the hull touches the ground) or on leaving the scene (x
    outside [0, 500] px or y above 500 px); truncated at ``max_steps``. Success: touchdown on the
    legs with |vx|, |vy| <= 30 px/s (the velocity at the start of the touchdown step) and
    |cos theta| <= 0.2 with sin theta > 0.

    ## Arguments
    ``max_steps`` (600 = 30 s), ``gravity`` (-50 px/s^2, in (-100, 0)), ``delta_reward`` (False),
    ``enable_wind`` (False), ``wind_power`` (3 N), ``turbulence_power`` (0.3 N m),
    ``fuel_capacity`` (None: unlimited; else seconds of full main-engine burn),
    ``outcome_reward`` (0; in [0, 1000]), ``time_penalty`` (0; in [0, 100]).
    """

    name = "direct_landing"
    component_names = ("distance", "heading", "vertical_speed", "time", "outcome")
    defaults = {
        "max_steps": 600,
        "gravity": GRAVITY_PX,
        "delta_reward": False,
        "enable_wind": False,
        "wind_power": PAPER_WIND_POWER,
        "turbulence_power": PAPER_TURBULENCE_POWER,
        "fuel_capacity": None,
        "outcome_reward": 0.0,
        "time_penalty": 0.0,
    }
    start_x, start_y, start_speed = DIRECT_START_X, DIRECT_START_Y, START_SPEED

    def paper_reward(self, state: LanderState) -> np.ndarray:
        _, sin_h = self.heading(state)
        return np.stack(
            [
                DISTANCE_WEIGHT * log_inverse(state.feet()[1] / UNITS_PER_PX, MIN_DISTANCE_PX),
                HEADING_WEIGHT * sin_h,
                log_inverse(state.qvel[:, 1] / UNITS_PER_PX, MIN_SPEED_PX),
            ],
            axis=1,
        )

    def step(
        self, state: LanderState, commands: np.ndarray, at_time_limit: np.ndarray
    ) -> tuple[np.ndarray, Outcome]:
        obs = self.observe(state)
        x_px, y_px = self.scene_position(state)
        touchdown = state.legs.any(axis=1) | state.hull
        left_scene = (x_px < 0.0) | (x_px > SCENE_PX) | (y_px > SCENE_PX)
        cos_h, sin_h = self.heading(state)
        soft = (np.abs(state.prev_velocity) <= SUCCESS_SPEED_PX * UNITS_PER_PX).all(axis=1)
        success = touchdown & ~state.hull & soft & self.heading_ok(cos_h, sin_h)
        outcome = Outcome(self._components(state), touchdown | left_scene, success)
        return obs, outcome
