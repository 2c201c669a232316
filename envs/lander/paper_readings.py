"""What the student paper leaves open, each as a named task option (docs/paper_readings.md).

The paper ("Learning Control Policies of Lunar Lander with Reinforced Signal") gives its scene,
gravity, frame rate, limits, reward functions and success test in a few sentences; wherever
those sentences admit more than one simulator, the paper's tasks take an option whose default
is rlpipe's reading, so that a run states its reading in its config and another reading is one
override away. This module holds the options' names, allowed values and checks and the tests
they select; :mod:`.paper` applies them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import options as opt

#: heading_test: "cos(theta) <= 0.2" read as |cos theta| <= 0.2 with sin theta > 0 (within
#: 11.5 deg of upright, "upright"), or as printed (cos theta <= 0.2: from 11.5 deg clockwise of
#: upright round through upside down, "as_printed").
HEADING_TESTS = ("upright", "as_printed")
#: speed_test: "v_x, v_y <= 30 px/s" read on the speeds' magnitudes ("absolute"), or on the
#: signed velocities as printed ("as_printed": any descent passes the v_y test).
SPEED_TESTS = ("absolute", "as_printed")
#: truncated_ends: which ends reach the learner as truncations (it bootstraps from their last
#: observation) rather than terminations: the time limit only ("time_limit"), none, or all of
#: them ("all": the paper's Algorithm 1, whose target r + gamma max Q(s', a') bootstraps every
#: stored step, the episode's last one included).
TRUNCATED_ENDS = ("time_limit", "none", "all")
#: distance: the "dist" of direct landing's 0.5 log(1/dist): the height of the feet's lowest
#: point above the ground ("feet"), or of the hull's reference point ("hull").
DISTANCES = ("feet", "hull")
#: speed_unit: the unit of the V_y inside the reward's log(1/V_y), by its time base in seconds:
#: px per second ("px/s"), px per frame of the paper's 20 fps sampling ("px/frame", 1/20 s) or
#: px per tick of the game's 60 fps before the paper changed its sampling ("px/tick", 1/60 s).
#: With log_floor's 1, a frame's unit leaves descents under 20 px/s free of the speed term and a
#: tick's under 60 px/s; the success test stays in px/s whatever the unit.
SPEED_UNITS = {"px/s": 1.0, "px/frame": 1.0 / 20.0, "px/tick": 1.0 / 60.0}

SCENE_RANGE = (0.0, 500.0)  # px: start positions lie in the paper's scene
MAX_START_SPEED = 100.0  # px/s
MAX_START_TILT = 90.0  # deg
MAX_START_SPIN = 90.0  # deg/s
MAX_LOG_FLOOR = 100.0  # px, px/s


@dataclass(frozen=True)
class Readings:
    """The checked reading options of a paper task (see the module's constants)."""

    start_x: tuple[float, float]  # px from the left edge
    start_y: tuple[float, float]  # px above the ground
    start_speed: float  # px/s: |vx|, |vy| drawn up to this
    start_tilt: float  # deg: |tilt from upright| drawn up to this
    start_spin: float  # deg/s: |turn rate| drawn up to this
    heading_test: str
    speed_test: str
    truncated_ends: str
    log_floor: float  # px and speed_unit: log(1/v) reads max(|v|, log_floor)
    speed_unit: str  # the reward's V_y unit (a SPEED_UNITS key)


#: The option names, in Readings' order.
NAMES = tuple(Readings.__dataclass_fields__)


def check(values: dict[str, Any]) -> Readings:
    """The reading options of ``values`` checked (one-line ValueError naming the option)."""
    return Readings(
        start_x=opt.check_interval("start_x", values["start_x"], *SCENE_RANGE),
        start_y=opt.check_interval("start_y", values["start_y"], *SCENE_RANGE),
        start_speed=opt.check_real("start_speed", values["start_speed"], 0.0, MAX_START_SPEED),
        start_tilt=opt.check_real("start_tilt", values["start_tilt"], 0.0, MAX_START_TILT),
        start_spin=opt.check_real("start_spin", values["start_spin"], 0.0, MAX_START_SPIN),
        heading_test=opt.check_choice("heading_test", values["heading_test"], HEADING_TESTS),
        speed_test=opt.check_choice("speed_test", values["speed_test"], SPEED_TESTS),
        truncated_ends=opt.check_choice("truncated_ends", values["truncated_ends"], TRUNCATED_ENDS),
        log_floor=opt.check_real(
            "log_floor", values["log_floor"], 0.0, MAX_LOG_FLOOR, open_low=True
        ),
        speed_unit=opt.check_choice("speed_unit", values["speed_unit"], tuple(SPEED_UNITS)),
    )


def heading_ok(test: str, limit: float, cos_h: np.ndarray, sin_h: np.ndarray) -> np.ndarray:
    """The paper's heading test "cos(theta) <= limit" as ``test`` reads it."""
    if test == "upright":
        return (np.abs(cos_h) <= limit) & (sin_h > 0.0)
    return cos_h <= limit


def speed_ok(test: str, limit: float, velocity_px: np.ndarray) -> np.ndarray:
    """The paper's speed test "v_x, v_y <= limit" on (N, 2) velocities as ``test`` reads it."""
    values = np.abs(velocity_px) if test == "absolute" else velocity_px
    return (values <= limit).all(axis=1)
