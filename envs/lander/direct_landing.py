"""The paper's ``direct_landing`` task (see :mod:`.paper` for the scene and its mapping)."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import options as opt
from .paper import (
    DIRECT_START_X,
    DIRECT_START_Y,
    DISTANCE_WEIGHT,
    GRAVITY_PX,
    HEADING_COS_LIMIT,
    HEADING_WEIGHT,
    PAPER_TURBULENCE_POWER,
    PAPER_WIND_POWER,
    READING_DEFAULTS,
    SCENE_PX,
    SUCCESS_SPEED_PX,
    UNITS_PER_PX,
    PaperTask,
    log_inverse,
)
from .paper_readings import DISTANCES
from .task_base import LanderState, Outcome

SHAPING = 3
"""Column of the "shaping" component."""
SHAPING_HEIGHT_PX = 100.0
"""Height that counts as one unit of the landing potential."""
MAX_LANDING_SHAPING = 1000.0
"""Upper bound of the landing_shaping option."""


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
    The paper's R = 0.5 log(1/dist) + 3 sin(theta) + log(1/|vy|) as components ``distance`` (dist:
    by default the height of the feet above the ground, px; ``distance``), ``heading`` and
    ``vertical_speed`` (V_y in ``speed_unit``, px/s by default); distances and speeds under
    ``log_floor`` (1 px, 1 px/s) count as it. With ``delta_reward=True`` each component is
    R_t - R_(t-1) (the paper's "delta of rewards"). The touchdown step's R is the lander's just
    before its first contact (a crash pays its impact speed, not the slower one after the impact).
    Two components are rlpipe's options, not the paper's, and 0 by default: ``time``, -time_penalty
    every step (so that hovering until the time limit cannot put off a failure), and ``outcome``,
    +outcome_reward on the last step of a successful episode, -outcome_reward on the last step of a
    failed one. ``shaping`` (rlpipe's, 0 by default) is potential-based shaping with
    ``landing_shaping``: the change of -landing_shaping * (height / 100 px + speed / 30 px/s +
    |cos theta| / 0.2) between two flying steps, none on the episode's last step.

    ## Starting State
    x in [100, 400] px, y in [350, 450] px, |vx|, |vy| <= 20 px/s, tilt within 5 deg, not turning
    (the paper's "more stable initial state"; options ``start_x``, ``start_y``, ``start_speed``,
    ``start_tilt``, ``start_spin``).

    ## Episode End
    Terminated at touchdown, the first contact of any part (a leg or the hull) with the ground
    in any physics step, or on leaving the scene (x outside [0, 500] px or y above 500 px);
    truncated at ``max_steps`` (``truncated_ends`` sets which ends are truncations). Success: a
    touchdown whose first contact is on the legs alone, judged on the lander just before it:
    |vx|, |vy| <= 30 px/s (``speed_test``) and |cos theta| <= 0.2 with sin theta > 0
    (``heading_test``). An impact that bounces is judged at the impact: a hard one is a crash,
    whatever the later contacts. The step's observation is the lander after the step.

    ## Arguments
    ``max_steps`` (600 = 30 s), ``gravity`` (-50 px/s^2, in (-100, 0)), ``delta_reward`` (False),
    ``enable_wind`` (False), ``wind_power`` (3 N), ``turbulence_power`` (0.3 N m),
    ``fuel_capacity`` (None: unlimited; else seconds of full main-engine burn),
    ``outcome_reward`` (0; in [0, 1000]), ``time_penalty`` (0; in [0, 100]),
    ``landing_shaping`` (0; in [0, 1000]), and the paper's readings (docs/paper_readings.md):
    ``start_x`` ([100, 400] px), ``start_y`` ([350, 450] px), ``start_speed`` (20 px/s),
    ``start_tilt`` (5 deg), ``start_spin`` (0 deg/s), ``heading_test`` ("upright" or
    "as_printed"), ``speed_test`` ("absolute" or "as_printed"), ``truncated_ends``
    ("time_limit", "none" or "all"), ``log_floor`` (1 px, px/s), ``distance`` ("feet" or
    "hull") and ``speed_unit`` ("px/s", "px/frame" or "px/tick").
    """

    name = "direct_landing"
    component_names = ("distance", "heading", "vertical_speed", "shaping", "time", "outcome")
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
        "landing_shaping": 0.0,
        "start_x": DIRECT_START_X,
        "start_y": DIRECT_START_Y,
        **READING_DEFAULTS,
        "distance": "feet",
    }

    def _configure(self, values: dict[str, Any]) -> None:
        super()._configure(values)
        self.landing_shaping = opt.check_real(
            "landing_shaping", values["landing_shaping"], 0.0, MAX_LANDING_SHAPING
        )
        self.distance = opt.check_choice("distance", values["distance"], DISTANCES)
        self._potential = np.zeros(self.num_envs)

    def potential(self, state: LanderState) -> np.ndarray:
        """rlpipe's landing potential, -landing_shaping * (height / 100 px + speed / 30 px/s +
        |cos theta| / 0.2): 0 for a lander at rest upright on the ground, -landing_shaping for
        each success limit (speed, heading) or 100 px of height away from it."""
        cos_h, _ = self.heading(state)
        height = state.feet()[1] / UNITS_PER_PX
        speed = np.hypot(state.qvel[:, 0], state.qvel[:, 1]) / UNITS_PER_PX
        return -self.landing_shaping * (
            np.maximum(height, 0.0) / SHAPING_HEIGHT_PX
            + speed / SUCCESS_SPEED_PX
            + np.abs(cos_h) / HEADING_COS_LIMIT
        )

    def start(self, index: np.ndarray, state: LanderState) -> np.ndarray:
        self._potential[index] = self.potential(state)
        return super().start(index, state)

    def height_px(self, state: LanderState) -> np.ndarray:
        """The paper's "dist", as the distance option reads it: the height (px) of the feet's
        lowest point or of the hull's reference point above the flat ground."""
        height = state.feet()[1] if self.distance == "feet" else state.qpos[:, 1]
        return height / UNITS_PER_PX

    def paper_reward(self, state: LanderState) -> np.ndarray:
        _, sin_h = self.heading(state)
        floor = self.log_floor
        return np.stack(
            [
                DISTANCE_WEIGHT * log_inverse(self.height_px(state), floor),
                HEADING_WEIGHT * sin_h,
                self.speed_term(state),
            ],
            axis=1,
        )

    def step(
        self, state: LanderState, commands: np.ndarray, at_time_limit: np.ndarray
    ) -> tuple[np.ndarray, Outcome]:
        obs = self.observe(state)
        # A touchdown is the first contact of any part in any physics step, and everything is
        # judged on the lander just before it: a hard impact that bounces (or slows the lander
        # before the step ends) is graded by its impact speed, and the step's reward is that
        # state's, not the slower one after the impact. Landers that touched nothing are judged
        # on the state after the step (state.impact is that state for them).
        judged = state.impact
        touchdown = state.touched
        x_px, y_px = self.scene_position(judged)
        left_scene = (x_px < 0.0) | (x_px > SCENE_PX) | (y_px > SCENE_PX)
        cos_h, sin_h = self.heading(judged)
        on_legs = touchdown & ~judged.hull  # the hull is not among the first parts to touch
        success = on_legs & self.speed_ok(judged) & self.heading_ok(cos_h, sin_h)
        components = self._components(judged)
        if self.landing_shaping:
            # Potential-based shaping (Ng et al. 1999) between two flying steps; the step that
            # ends the episode gets none (its verdict is the outcome), as in Gymnasium's lander,
            # whose crash and rest rewards replace the step's shaping.
            potential = self.potential(judged)
            shaping = np.where(touchdown | left_scene, 0.0, potential - self._potential)
            components[:, SHAPING] = shaping
            self._potential = potential
        outcome = Outcome(components, touchdown | left_scene, success)
        return obs, outcome
