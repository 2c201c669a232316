"""The paper's touchdown, judged on scripted impacts: real MuJoCo episodes of direct landing.

Each test places one lander a little above the flat ground with a chosen velocity and tilt, the
engines off, and steps the task. A touchdown is the first contact of any part in any physics
step, judged on the lander just before it: hard impacts crash (and pay their impact speed), soft
ones land, a bounce is judged at its impact, a tilted touchdown fails the heading test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import NEUTRAL, impact_speed_px, scripted_landing, step_until_touchdown
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.paper import UNITS_PER_PX


def test_a_soft_upright_touchdown_lands():
    batch = scripted_landing(feet_px=2.0, vy_px=-15.0)
    result = step_until_touchdown(batch)
    assert result.success[0]
    assert not batch.physics.impacts.hull[0]  # on the legs
    judged = abs(batch.physics.impacts.q[0, 6]) / UNITS_PER_PX
    assert judged == pytest.approx(impact_speed_px(2.0, -15.0), abs=1.0)  # 20.6 px/s


def test_a_hard_touchdown_crashes_and_pays_its_impact_speed():
    """150 px/s onto the legs: a crash, though the first contact is on the legs and the impact
    has slowed the lander by the end of the step; the step's vertical_speed term is
    log(1/|vy|) at the impact, not at the slower speed after it."""
    batch = scripted_landing(feet_px=2.0, vy_px=-150.0)
    result = step_until_touchdown(batch)
    assert not result.success[0]
    assert not batch.physics.impacts.hull[0]  # the legs touched first
    impact = impact_speed_px(2.0, -150.0)
    after = abs(batch.physics.qvel[0, 1]) / UNITS_PER_PX
    assert after < impact - 10.0  # the impact took speed off within the step
    column = batch.task.component_names.index("vertical_speed")
    assert result.components[0, column] == pytest.approx(-math.log(impact), abs=0.01)


def test_with_delta_rewards_a_crash_returns_less_than_a_landing():
    """The deltas telescope to R(touchdown) - R(start), and both episodes share R(start) (the
    batch's start, seed 0, before the scripted state is placed): the crash returns less than
    the soft landing by log of their impact speeds' ratio (the touchdown's distance and heading
    terms are the same)."""
    returns = {}
    for name, vy in (("soft", -15.0), ("hard", -150.0)):
        batch = scripted_landing(feet_px=2.0, vy_px=vy, delta_reward=True)
        total = 0.0
        for _ in range(40):
            result = batch.step(NEUTRAL)
            total += float(result.reward[0])
            if result.terminated[0]:
                break
        returns[name] = total
    ratio = impact_speed_px(2.0, -150.0) / impact_speed_px(2.0, -15.0)
    assert returns["soft"] - returns["hard"] == pytest.approx(math.log(ratio), abs=0.05)


def test_a_bounce_is_judged_at_its_impact():
    """At 80 px/s the lander lands on its legs, which swing in and push it back up: it leaves
    the ground for whole steps, then comes down at a few px/s. The episode's verdict is the
    impact's, a crash, on the first step; the later, gentle contact (which would pass the speed
    test) comes after the end."""
    batch = scripted_landing(feet_px=2.3, vy_px=-80.0)
    first = batch.step(NEUTRAL)
    assert first.terminated[0] and not first.success[0]
    assert abs(batch.physics.impacts.q[0, 6]) / UNITS_PER_PX > 30.0
    # The same lander, stepped on as if the episode went on: it bounces clear, then touches
    # down again gently (the task would call that contact a landing).
    touched = []
    gentle_later_landing = False
    for _ in range(30):
        result = batch.step(NEUTRAL)
        touched.append(bool(batch.physics.impacts.touched[0]))
        if len(touched) > 1 and touched[-1] and not touched[-2]:  # a new first contact
            gentle_later_landing |= bool(result.success[0])
    assert not all(touched), "the lander should leave the ground after the impact"
    assert gentle_later_landing


def test_a_tilted_touchdown_fails_the_heading_test():
    """Slow (about 15 px/s) but 20 deg from upright: not a landing."""
    batch = scripted_landing(feet_px=2.0, vy_px=-10.0, tilt_deg=20.0)
    result = step_until_touchdown(batch)
    assert abs(batch.physics.impacts.q[0, 6]) / UNITS_PER_PX < 30.0
    assert not result.success[0]
    upright = scripted_landing(feet_px=2.0, vy_px=-10.0, tilt_deg=5.0)
    assert step_until_touchdown(upright).success[0]


@pytest.mark.parametrize("action", [2, 3])
def test_turning_constantly_never_lands(action):
    """Issue 19: holding a turn landed 4 % of episodes by crash-bounces; now none (100 landers,
    each from the task's own start)."""
    batch = LanderBatch(100, "direct_landing", seed=19)
    batch.reset()
    done = np.zeros(100, dtype=bool)
    success = np.zeros(100, dtype=bool)
    while not done.all():
        result = batch.step(np.full(100, action))
        ending = ~done & (result.terminated | result.truncated)
        success |= ending & result.success
        done |= ending
    assert not success.any()
