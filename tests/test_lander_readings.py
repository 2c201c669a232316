"""The paper's readings as task options (docs/paper_readings.md): checked, and each one acting."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import impact_speed_px, scripted_landing, step_until_touchdown
from rlpipe.envs import LanderEnv
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.heuristic import heuristic_action
from rlpipe.envs.lander.paper import UNITS_PER_PX
from rlpipe.envs.lander.paper_readings import NAMES

PAPER_TASKS = ("direct_landing", "stable_control")


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("start_x", [300, 200]),
        ("start_x", [0, 600]),
        ("start_y", "high"),
        ("start_y", [100]),
        ("start_speed", -1.0),
        ("start_tilt", 120.0),
        ("start_spin", float("nan")),
        ("heading_test", "loose"),
        ("speed_test", 30),
        ("truncated_ends", "time"),
        ("log_floor", 0.0),
        ("distance", "ground"),
        ("speed_unit", "px/min"),
    ],
)
def test_bad_readings_raise_one_clear_line(name, value):
    with pytest.raises(ValueError, match=name) as info:
        LanderEnv(num_envs=1, task="direct_landing", **{name: value})
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("task", PAPER_TASKS)
def test_every_reading_is_an_option_with_its_default(task):
    batch = LanderBatch(1, task, seed=0)
    options = batch.task.options
    for name in NAMES:
        assert name in options
    assert options["heading_test"] == "upright" and options["truncated_ends"] == "time_limit"
    assert ("distance" in options) == (task == "direct_landing")


def test_start_options_set_the_start():
    batch = LanderBatch(
        200,
        "direct_landing",
        seed=1,
        start_x=[240, 260],
        start_y=[300, 310],
        start_speed=5.0,
        start_tilt=1.0,
        start_spin=3.0,
    )
    batch.reset()
    q = batch.physics.q
    x_px = (q[:, 0] + 10.0) / UNITS_PER_PX
    assert x_px.min() >= 240 - 1e-6 and x_px.max() <= 260 + 1e-6
    y_px = q[:, 1] / UNITS_PER_PX
    assert y_px.min() >= 300 - 1e-6 and y_px.max() <= 310 + 1e-6
    assert np.abs(q[:, 5:7]).max() / UNITS_PER_PX <= 5.0 + 1e-6
    assert np.abs(np.degrees(q[:, 2])).max() <= 1.0 + 1e-6
    spin = np.abs(np.degrees(q[:, 7]))
    assert spin.max() <= 3.0 + 1e-6 and spin.max() > 2.0  # drawn, up to the bound


def test_heading_test_reads_the_inequality_as_printed_on_request():
    """Tilted 20 deg counter-clockwise (theta = 110 deg, cos theta = -0.34): fails |cos| <= 0.2,
    passes cos <= 0.2 as printed."""
    for test, landed in (("upright", False), ("as_printed", True)):
        batch = scripted_landing(feet_px=2.0, vy_px=-10.0, tilt_deg=20.0, heading_test=test)
        assert bool(step_until_touchdown(batch).success[0]) == landed


def test_speed_test_as_printed_lets_any_descent_pass():
    for test, landed in (("absolute", False), ("as_printed", True)):
        batch = scripted_landing(feet_px=2.0, vy_px=-60.0, speed_test=test)
        assert bool(step_until_touchdown(batch).success[0]) == landed


def test_distance_and_log_floor_change_the_distance_term():
    """Just before a soft touchdown: the feet's height is under 1 px (the log floor: term 0),
    the hull's about 16 px; a floor of 5 px caps log(1/dist) at -log(5)."""
    terms = {}
    for key, options in (
        ("feet", {}),
        ("hull", {"distance": "hull"}),
        ("feet, floor 5", {"log_floor": 5.0}),
    ):
        batch = scripted_landing(feet_px=2.0, vy_px=-15.0, **options)
        result = step_until_touchdown(batch)
        terms[key] = result.components[0, batch.task.component_names.index("distance")]
    assert terms["feet"] == pytest.approx(0.0, abs=1e-6)
    assert terms["hull"] == pytest.approx(-0.5 * math.log(16.0), abs=0.1)
    assert terms["feet, floor 5"] == pytest.approx(-0.5 * math.log(5.0), abs=1e-6)


def test_speed_unit_changes_the_speed_term_not_the_success_test():
    """A touchdown at about 42 px/s (a fall from 2 px at 40 px/s): in px per 20 fps frame the
    speed term is log(20) above the px/s one (2.1 px/frame), in px per 60 fps tick it is under
    the floor (0.7 px/tick: term 0); the crash stays a crash in every unit."""
    terms = {}
    for unit in ("px/s", "px/frame", "px/tick"):
        batch = scripted_landing(feet_px=2.0, vy_px=-40.0, speed_unit=unit)
        result = step_until_touchdown(batch)
        assert not result.success[0]
        terms[unit] = result.components[0, batch.task.component_names.index("vertical_speed")]
    speed = impact_speed_px(2.0, -40.0)
    assert terms["px/s"] == pytest.approx(-math.log(speed), abs=0.05)
    assert terms["px/frame"] - terms["px/s"] == pytest.approx(math.log(20.0), abs=1e-5)
    assert terms["px/tick"] == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("unit", ["px/frame", "px/tick"])
def test_speed_unit_acts_in_stable_control(unit):
    """Stable control's log(1/V_y) in the chosen unit: from the same state (falling at
    100 px/s), the term differs from the px/s one by log of the frames per second."""
    per_second = {"px/frame": 20.0, "px/tick": 60.0}[unit]
    terms = []
    for options in ({}, {"speed_unit": unit}):
        batch = LanderBatch(1, "stable_control", seed=0, **options)
        batch.reset()
        qvel = batch.physics.qvel.copy()
        qvel[0, 1] = -100.0 * UNITS_PER_PX
        batch.physics.set_state(np.array([0]), batch.physics.qpos.copy(), qvel)
        result = batch.step(np.zeros(1, dtype=np.int64))
        terms.append(result.components[0, batch.task.component_names.index("vertical_speed")])
    assert terms[1] - terms[0] == pytest.approx(math.log(per_second), abs=1e-5)


@pytest.mark.parametrize("task", PAPER_TASKS)
@pytest.mark.parametrize("ends", ["time_limit", "none", "all"])
def test_truncated_ends_sets_what_the_learner_sees(task, ends):
    """Four landers fall (touchdowns), four hover (stable control's scripted controller, until
    the 100-step limit): the ends come out as truncations or terminations as truncated_ends
    says."""
    limit = 100
    batch = LanderBatch(8, task, seed=3, max_steps=limit, truncated_ends=ends)
    observation = batch.reset()
    fall = np.arange(8) < 4
    seen = {"terminated": 0, "truncated": 0, "time_limit": 0, "earlier": 0}
    for _ in range(250):
        at_limit = batch.steps + 1 >= limit
        hover = heuristic_action(observation, "stable_control")
        result = batch.step(np.where(fall, 0, hover))
        ended = result.terminated | result.truncated
        assert not (result.terminated & result.truncated).any()
        seen["terminated"] += int(result.terminated.sum())
        seen["truncated"] += int(result.truncated.sum())
        seen["time_limit"] += int((ended & at_limit).sum())
        seen["earlier"] += int((ended & ~at_limit).sum())
        if ends == "time_limit":
            assert np.array_equal(result.truncated, ended & at_limit)
        observation = batch.reset(np.flatnonzero(ended))
    assert seen["time_limit"] > 0 and seen["earlier"] > 0  # both kinds of end happened
    if ends == "none":
        assert seen["truncated"] == 0
    if ends == "all":
        assert seen["terminated"] == 0
