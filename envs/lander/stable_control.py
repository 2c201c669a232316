"""The paper's ``stable_control`` task (see :mod:`.paper` for the scene and its mapping)."""

from __future__ import annotations

import numpy as np

from .direct_landing import DirectLandingTask
from .paper import (
    BOUNDARY_DIVISOR,
    BOUNDARY_OFFSET,
    HEADING_WEIGHT,
    MIN_SPEED_PX,
    SCENE_PX,
    STABLE_START_X,
    STABLE_START_Y,
    START_SPEED,
    SUCCESS_SPEED_PX,
    UNITS_PER_PX,
    PaperTask,
    log_inverse,
)
from .task_base import LanderState, Outcome


class StableControlTask(PaperTask):
    """The paper's stable control: hover in the scene, upright and slow, until the time limit.

    ## Description
    The paper's second task, in the same scene: keep the lander away from the boundaries (the
    ground included), upright and slow, for the whole episode, with a limited fuel tank.

    ## Action Space
    As :class:`DirectLandingTask`.

    ## Observation Space
    As :class:`DirectLandingTask`.

    ## Rewards
    The paper's R = -k + 3 sin(theta) + log(1/|vy|) with k = max{x, y, x', y'} / 10 - 25 (px;
    x' = 500 - x, y' = 500 - y, so k is 0 at the centre and 25 at an edge), as components
    ``boundary`` (-k), ``heading`` and ``vertical_speed``; speeds under 1 px/s count as 1.
    ``delta_reward=True`` gives R_t - R_(t-1) per component. Components ``time`` and
    ``outcome``: as in :class:`DirectLandingTask` (0 unless ``time_penalty`` /
    ``outcome_reward`` is set).

    ## Starting State
    Near the centre: x, y in [225, 275] px, |vx|, |vy| <= 10 px/s, tilt within 5 deg.

    ## Episode End
    Terminated when the lander touches a boundary (the hull leaves [0, 500] px in x or y, or any
    part touches the ground) or runs out of fuel; truncated at ``max_steps``. Success: reaching the
    time limit in the scene, upright (|cos theta| <= 0.2, sin theta > 0) and slow (|vx|, |vy| <=
    30 px/s).

    ## Arguments
    As :class:`DirectLandingTask`, except ``fuel_capacity`` (20 s of full main-engine burn: the
    paper ends an episode when the fuel runs out; hovering burns about 0.5 s per second).
    """

    name = "stable_control"
    component_names = ("boundary", "heading", "vertical_speed", "time", "outcome")
    defaults = {  # direct landing's options but its landing shaping; the paper's fuel limit
        **{k: v for k, v in DirectLandingTask.defaults.items() if k != "landing_shaping"},
        "fuel_capacity": 20.0,
    }
    start_x, start_y, start_speed = STABLE_START_X, STABLE_START_Y, START_SPEED / 2

    def paper_reward(self, state: LanderState) -> np.ndarray:
        x_px, y_px = self.scene_position(state)
        farthest = np.maximum.reduce([x_px, y_px, SCENE_PX - x_px, SCENE_PX - y_px])
        _, sin_h = self.heading(state)
        return np.stack(
            [
                -(farthest / BOUNDARY_DIVISOR - BOUNDARY_OFFSET),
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
        inside = (x_px > 0.0) & (x_px < SCENE_PX) & (y_px > 0.0) & (y_px < SCENE_PX)
        grounded = state.legs.any(axis=1) | state.hull
        terminated = ~inside | grounded
        cos_h, sin_h = self.heading(state)
        slow = (np.abs(state.qvel[:, :2]) <= SUCCESS_SPEED_PX * UNITS_PER_PX).all(axis=1)
        success = at_time_limit & ~terminated & slow & self.heading_ok(cos_h, sin_h)
        return obs, Outcome(self._components(state), terminated, success)
