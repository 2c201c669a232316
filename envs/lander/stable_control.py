"""The paper's ``stable_control`` task (see :mod:`.paper` for the scene and its mapping)."""

from __future__ import annotations

import numpy as np

from .direct_landing import DirectLandingTask
from .paper import (
    BOUNDARY_DIVISOR,
    BOUNDARY_OFFSET,
    HEADING_WEIGHT,
    SCENE_PX,
    STABLE_START_X,
    STABLE_START_Y,
    START_SPEED,
    PaperTask,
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
    ``boundary`` (-k), ``heading`` and ``vertical_speed`` (V_y in ``speed_unit``); speeds under
    ``log_floor`` (1 px/s) count as it. ``delta_reward=True`` gives R_t - R_(t-1) per component; a
    step that touches the ground pays R of the lander just before its first contact. Components
    ``time`` and ``outcome``: as in :class:`DirectLandingTask` (0 unless ``time_penalty`` /
    ``outcome_reward`` is set).

    ## Starting State
    Near the centre: x, y in [225, 275] px, |vx|, |vy| <= 10 px/s, tilt within 5 deg, not turning
    (options ``start_x``, ``start_y``, ``start_speed``, ``start_tilt``, ``start_spin``).

    ## Episode End
    Terminated when the lander touches a boundary (the hull leaves [0, 500] px in x or y, or any
    part touches the ground in any physics step) or runs out of fuel; truncated at ``max_steps``
    (``truncated_ends``). Success: reaching the time limit in the scene, upright (|cos theta| <=
    0.2, sin theta > 0; ``heading_test``) and slow (|vx|, |vy| <= 30 px/s; ``speed_test``).

    ## Arguments
    As :class:`DirectLandingTask` but ``landing_shaping`` and ``distance`` (its reward has no
    distance term), with stable control's start (above) and ``fuel_capacity`` 20 s of full
    main-engine burn (the paper ends an episode when the fuel runs out, without a figure;
    hovering burns about 0.5 s per second).
    """

    name = "stable_control"
    component_names = ("boundary", "heading", "vertical_speed", "time", "outcome")
    defaults = {  # direct landing's options but its own; the paper's fuel limit and start
        **{
            k: v
            for k, v in DirectLandingTask.defaults.items()
            if k not in ("landing_shaping", "distance")
        },
        "fuel_capacity": 20.0,
        "start_x": STABLE_START_X,
        "start_y": STABLE_START_Y,
        "start_speed": START_SPEED / 2,
    }

    def paper_reward(self, state: LanderState) -> np.ndarray:
        x_px, y_px = self.scene_position(state)
        farthest = np.maximum.reduce([x_px, y_px, SCENE_PX - x_px, SCENE_PX - y_px])
        _, sin_h = self.heading(state)
        return np.stack(
            [
                -(farthest / BOUNDARY_DIVISOR - BOUNDARY_OFFSET),
                HEADING_WEIGHT * sin_h,
                self.speed_term(state),
            ],
            axis=1,
        )

    def step(
        self, state: LanderState, commands: np.ndarray, at_time_limit: np.ndarray
    ) -> tuple[np.ndarray, Outcome]:
        obs = self.observe(state)
        # A contact with the ground in any physics step ends the episode, and its step is
        # judged on the lander just before it (state.impact; the state after the step for the
        # landers that touched nothing).
        judged = state.impact
        x_px, y_px = self.scene_position(judged)
        inside = (x_px > 0.0) & (x_px < SCENE_PX) & (y_px > 0.0) & (y_px < SCENE_PX)
        terminated = ~inside | state.touched
        cos_h, sin_h = self.heading(judged)
        upright_and_slow = self.speed_ok(judged) & self.heading_ok(cos_h, sin_h)
        success = at_time_limit & ~terminated & upright_and_slow
        return obs, Outcome(self._components(judged), terminated, success)
