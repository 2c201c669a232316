"""The lander's MuJoCo physics behaves like a lander: free fall, thrust, steering, legs."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from rlpipe.envs.lander import terrain
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.land import FPS, START_Z
from rlpipe.envs.lander.physics import STATE_SPEC, LanderPhysics

GRAVITY = -10.0
CONTROL_DT = 1.0 / FPS
X, Z, ANGLE, LEFT_LEG, RIGHT_LEG = range(5)


def physics_at(qpos: list[float], qvel: list[float] | None = None, n: int = 1) -> LanderPhysics:
    """``n`` landers at ``qpos`` (x, z, angle) over flat ground, legs on their stops, no engine
    fired yet."""
    physics = LanderPhysics(n, CONTROL_DT, GRAVITY)
    index = np.arange(n)
    physics.set_terrain(index, np.tile(terrain.flat_heights(), (n, 1)))
    velocity = np.zeros((n, physics.nv)) if qvel is None else np.tile(qvel, (n, 1))
    physics.set_state(index, np.tile([*qpos, *physics.leg_rest], (n, 1)), velocity)
    return physics


def controls(physics: LanderPhysics, **throttle: float) -> np.ndarray:
    ctrl = np.zeros((physics.num_envs, physics.nu))
    for name, value in throttle.items():
        ctrl[:, physics.actuator[name]] = value
    return ctrl


def test_free_fall_matches_half_g_t_squared():
    # From the task's start height, until just before the feet would reach the pad.
    physics = physics_at([0.0, START_Z, 0.0])
    idle = controls(physics)
    steps = 65
    for _ in range(steps):
        legs, hull = physics.step(idle)
        assert not legs.any() and not hull.any()
    t = steps * CONTROL_DT
    drop = START_Z - physics.qpos[0, Z]
    assert drop == pytest.approx(-GRAVITY * t**2 / 2, rel=0.01)
    assert physics.qvel[0, Z] == pytest.approx(GRAVITY * t, rel=1e-9)
    # Straight down: the legs' mirror-image motions cancel to rounding.
    assert abs(physics.qpos[0, X]) < 1e-9 and abs(physics.qpos[0, ANGLE]) < 1e-9


def test_main_engine_lifts_the_lander():
    physics = physics_at([0.0, START_Z, 0.0])
    full = controls(physics, main_engine=1.0)
    steps = 25
    for _ in range(steps):
        physics.step(full)
    t = steps * CONTROL_DT
    acceleration = physics.qvel[0, Z] / t
    thrust_to_weight = (acceleration - GRAVITY) / -GRAVITY
    assert thrust_to_weight > 1.0
    # Gymnasium's lander: 13 * 4/30 N s per 1/50 s on 4.96 kg against gravity 10 -> 1.75.
    assert thrust_to_weight == pytest.approx(1.75, rel=0.02)
    assert physics.qpos[0, Z] > START_Z


def test_side_engines_turn_and_push_the_expected_way():
    # Gymnasium's action 1 ("left") pushes the lander left and turns it counter-clockwise;
    # action 3 ("right") mirrors it. Through the task, with its random engine dispersion.
    batch = LanderBatch(2, "land", seed=3, num_threads=0)
    batch.reset()
    start = batch.physics.qvel.copy()
    for _ in range(10):
        batch.step(np.array([1, 3]))
    velocity = batch.physics.qvel - start
    angle = batch.physics.qpos[:, ANGLE]
    assert velocity[0, X] < 0 and velocity[0, ANGLE] > 0 and angle[0] > 0
    assert velocity[1, X] > 0 and velocity[1, ANGLE] < 0 and angle[1] < 0


def lowest_hull_point(physics: LanderPhysics) -> float:
    """Height of the hull box's lowest corner (lander 0)."""
    hull = physics.model.geom("hull")
    x, z, angle = physics.qpos[0, :3]
    corners = [
        (sx * hull.size[0], hull.pos[2] + sz * hull.size[2]) for sx in (-1, 1) for sz in (-1, 1)
    ]
    return min(z + np.sin(angle) * cx + np.cos(angle) * cz for cx, cz in corners)


def test_legs_stand_rigid_and_give_only_to_hard_touchdowns():
    """Box2D's legs (LEG_SPRING_TORQUE): a motor holds each leg on its stop with up to 40 N m.
    Standing needs less, so a lander at rest stands on straight legs, its hull 0.27 above the
    ground (Box2D: 0.27); a touchdown at 1 unit/s swings them in (Box2D: 0.12 rad) and they come
    back; at 2.5 units/s they swing to their second stop and the hull hits the ground (Box2D
    too, measured with the same drops)."""
    # Feet 0.07 above the pad (the lander's origin 0.7 above it), coming down at 1 unit/s.
    physics = physics_at([0.0, 0.7, 0.0], qvel=[0.0, -1.0, 0.0, 0.0, 0.0])
    idle = controls(physics)
    touched, deepest = False, 0.0
    for _ in range(150):
        legs, hull = physics.step(idle)
        assert not hull.any(), "a touchdown at 1 unit/s must not hit the hull"
        touched |= bool(legs.all())
        deepest = max(deepest, physics.qpos[0, LEFT_LEG], physics.qpos[0, RIGHT_LEG])
    assert touched
    assert 0.05 < deepest < 0.3  # radians: the legs gave, and stopped well short of 0.5
    # At rest on straight legs: back on their stops, the hull high above the pad.
    np.testing.assert_allclose(physics.qpos[0, [LEFT_LEG, RIGHT_LEG]], physics.leg_rest, atol=2e-3)
    assert np.abs(physics.qvel[0]).max() < 1e-3  # comes to rest: no limit cycle
    assert lowest_hull_point(physics) == pytest.approx(0.27, abs=0.02)

    hard = physics_at([0.0, 0.7, 0.0], qvel=[0.0, -2.5, 0.0, 0.0, 0.0])
    crashed, deepest = False, 0.0
    for _ in range(50):
        _, hull = hard.step(idle)
        crashed |= bool(hull[0])
        deepest = max(deepest, hard.qpos[0, LEFT_LEG])
    assert crashed
    assert deepest > 0.25  # swung in, towards the second stop at 0.5


def test_uneven_terrain_is_solid_and_sloped():
    heights = terrain.flat_heights()
    heights[7:] = [0.5, 1.5, 2.5, 3.0]
    physics = LanderPhysics(1, CONTROL_DT, GRAVITY)
    physics.set_terrain(np.array([0]), heights[None])
    x = 7.0
    ground = terrain.ground_height(heights, np.array([x]))[0]
    physics.set_state(np.array([0]), np.array([[x, ground + 2.0, 0, 0, 0]]), np.zeros((1, 5)))
    idle = controls(physics)
    touched = False
    for _ in range(50):
        legs, hull = physics.step(idle)
        touched |= bool(legs.any() or hull.any())
    assert touched
    feet_x, feet_bottom = physics.feet(physics.qpos)
    # The lander rests on the slope, not on the pad level below it.
    assert feet_bottom[0] > 0.3
    assert physics.qpos[0, ANGLE] > 0.05  # tilted by the rising slope (counter-clockwise)


def test_terrain_bounds_fit_each_box_and_change_no_contact():
    """Each terrain box's broadphase bounds are its own size after a reset; landers with the
    loose bounds that hold any terrain fly, touch down and crash exactly the same."""
    batches = []
    for tight in (True, False):
        batch = LanderBatch(32, seed=5)
        batch.physics.tight_bounds = tight
        batch.reset()
        batches.append(batch)
    rows = batches[0].physics.terrain_geoms
    for i in range(32):
        tight, loose = (batch.physics.model_of(i) for batch in batches)
        np.testing.assert_array_equal(tight.geom_aabb[rows, 3:], tight.geom_size[rows])
        np.testing.assert_array_equal(tight.geom_size[rows], loose.geom_size[rows])
        assert (tight.geom_aabb[rows, 3] < loose.geom_aabb[rows, 3]).all()  # the half lengths
    actions = np.random.default_rng(0).integers(4, size=(300, 32))
    ended = 0
    for action in actions:
        tight, loose = (batch.step(action) for batch in batches)
        np.testing.assert_array_equal(tight.observation, loose.observation)
        np.testing.assert_array_equal(tight.terminated, loose.terminated)
        done = np.flatnonzero(tight.terminated | tight.truncated)
        ended += done.size
        for batch in batches:
            batch.reset(done)
    assert ended > 32  # episodes ended (touchdowns and crashes) and the landers were reset


@pytest.mark.parametrize("threads", [1, 2])
def test_each_lander_steps_as_one_mjdata_stepped_on(threads):
    """A control step carries each lander's whole state to the next, the solver's warm start
    included: lander i matches, bit for bit, a plain MjData of its own model (its terrain)
    advanced by mj_step, whatever the number of threads."""
    batch = LanderBatch(40, seed=7, num_threads=threads)
    batch.reset()
    physics = batch.physics
    lander = 5
    model = physics.model_of(lander)
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, physics.state[lander], STATE_SPEC)
    rng = np.random.default_rng(0)
    touched = False
    for _ in range(200):
        ctrl = np.zeros((40, physics.nu))
        ctrl[:, physics.actuator["main_engine"]] = rng.uniform(0.0, 1.0, 40)
        ctrl[:, physics.actuator["left_engine"]] = rng.uniform(0.0, 0.2, 40)
        legs, hull = physics.step(ctrl)
        touched |= bool(legs[lander].any() or hull[lander])
        data.ctrl[:] = ctrl[lander]
        mujoco.mj_step(model, data, physics.frame_skip)
        np.testing.assert_array_equal(physics.qpos[lander], data.qpos)
        np.testing.assert_array_equal(physics.qvel[lander], data.qvel)
    assert touched  # the comparison covers ground contact, where the warm start matters
