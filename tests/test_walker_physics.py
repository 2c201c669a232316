"""The walker's MuJoCo physics behaves like the lecture's Cartoon Walker: legs go where they are
told, the lecture's gait walks, lifting both legs is a fall, and the 16-state model estimated
from random actions has the cartoon's rewards, except where physics lets a foot slide."""

from __future__ import annotations

import numpy as np
import pytest

from rlpipe.envs import WalkerEnv
from rlpipe.envs.walker.abstraction import (
    FALLEN,
    HIP_SWING,
    LIFT_UP,
    count_transitions,
    estimate_finite_mdp,
    finite_mdp_from_counts,
    gait_cycle,
    measured_states,
    state_of_targets,
    targets_of_states,
)
from rlpipe.envs.walker.core import WalkerBatch
from rlpipe.envs.walker.physics import (
    LEFT_HIP,
    LEFT_LIFT,
    PITCH,
    RIGHT_HIP,
    RIGHT_LIFT,
    WalkerPhysics,
    X,
    Z,
)
from rlpipe.envs.walker.task import FALL_PENALTY, FRICTION_RANGE, MASS_SCALE_RANGE
from rlpipe.tabular import policy_iteration

TOGGLES = (1, 3, 4, 12)
LECTURE_GAIT = [1, 2, 3, 7, 4, 8, 12, 13]
STROKES = {1, 4}  # the gait's states reached by a stroke (13 -> 1 and 7 -> 4)


def action_to(state: int, following: int) -> int:
    """The lecture's action that toggles ``state`` into ``following``."""
    return TOGGLES.index(state ^ following)


def walk(batch: WalkerBatch, cycle: list[int], steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Step every walker along ``cycle`` (state indices) ``steps`` times; (dx (steps, N),
    terminated (steps, N))."""
    dx, ended = [], []
    for t in range(steps):
        action = np.array([action_to(s, cycle[t % len(cycle)]) for s in batch.state])
        before = batch.torso_x
        result = batch.step(action)
        dx.append(batch.torso_x - before)
        ended.append(result.terminated)
    return np.array(dx), np.array(ended)


def test_the_16_state_index_matches_the_cartoon_walkers():
    # Position p of a leg: 0 back-down, 1 back-up, 2 forward-up, 3 forward-down; s = 4 L + R.
    for s in range(16):
        encoded = targets_of_states(np.array([s]))
        assert state_of_targets(encoded)[0] == s
        for a, toggle in enumerate(TOGGLES):
            # Each action changes exactly one joint target: the lecture's table.
            changed = np.flatnonzero(targets_of_states(np.array([s ^ toggle]))[0] != encoded[0])
            assert changed.tolist() == [a]
    right_up_forward = targets_of_states(np.array([2]))[0]
    assert right_up_forward.tolist() == [1.0, 1.0, -1.0, -1.0]


def test_a_toggled_leg_moves_to_its_target_under_physics():
    batch = WalkerBatch(1, seed=0, vary_physics=False)
    batch.reset()
    q = batch.physics.qpos
    assert q[0, RIGHT_HIP] == pytest.approx(-HIP_SWING, abs=0.05) and q[0, RIGHT_LIFT] < 0.01
    batch.step(np.array([0]))  # right leg up
    assert q[0, RIGHT_LIFT] == pytest.approx(LIFT_UP, abs=0.01)
    assert q[0, LEFT_LIFT] < 0.01  # the other leg stands
    batch.step(np.array([1]))  # right leg forward (in the air)
    assert q[0, RIGHT_HIP] == pytest.approx(HIP_SWING, abs=0.05)
    batch.step(np.array([0]))  # right leg down
    assert q[0, RIGHT_LIFT] < 0.01 and batch.contacts[0].all()
    assert measured_states(q)[0] == batch.state[0] == 3
    batch.step(np.array([3]))  # left leg forward with both feet down: a foot drags
    assert q[0, LEFT_HIP] > 0.0 and measured_states(q)[0] == 15


def test_the_lecture_gait_walks_forward():
    batch = WalkerBatch(8, seed=1)
    batch.reset()
    start = batch.torso_x
    cycles = 4
    dx, ended = walk(batch, LECTURE_GAIT, 8 * cycles)
    assert not ended.any()
    speed = (batch.torso_x - start) / (8 * cycles * batch.physics.control_dt)
    # About 0.09 m/s: two strokes of 0.2 m per 8 actions of 0.5 s (measured 0.086-0.095).
    assert (speed > 0.07).all() and (speed < 0.12).all()
    # The torso moves on the strokes only: the standing leg swung back while the other is up.
    # (The first action, 0 -> 1, only lifts the right leg.)
    strokes = [t for t in range(1, 8 * cycles) if LECTURE_GAIT[t % 8] in STROKES]
    others = [t for t in range(8 * cycles) if t not in strokes]
    assert (dx[strokes] > 0.15).all()
    assert (np.abs(dx[others]) < 0.05).all()
    assert np.abs(batch.physics.qpos[:, PITCH]).max() < 0.1  # upright all the way


def test_lifting_both_legs_is_a_fall_that_ends_the_episode():
    batch = WalkerBatch(1, seed=2)
    batch.reset()
    batch.step(np.array([0]))  # right up: standing on the left leg
    result = batch.step(np.array([2]))  # left up too: state 5, both legs up
    assert result.state[0] == 5 and result.terminated[0]
    assert result.components[0, 1] == FALL_PENALTY
    assert batch.physics.qpos[0, Z] < batch.task.fall_height


def test_the_task_calls_a_fall_on_height_or_pitch():
    batch = WalkerBatch(4, seed=0)
    task = batch.task
    qpos = np.zeros((4, 9))
    qpos[:, Z] = task.standing_height
    qpos[1, Z] = task.fall_height - 0.01
    qpos[2, PITCH] = 0.6
    qpos[3, PITCH] = -0.6
    qpos[:, X] = 0.1
    components, fallen = task.outcome(qpos, np.zeros(4))
    assert fallen.tolist() == [False, True, True, True]
    assert components[:, 1].tolist() == [0.0, FALL_PENALTY, FALL_PENALTY, FALL_PENALTY]
    np.testing.assert_allclose(components[:, 0], 0.1 * task.reward_per_metre, rtol=1e-6)


def test_physics_varies_per_walker_within_its_ranges():
    batch = WalkerBatch(16, seed=3)
    batch.reset()
    friction, masses = batch.physics.friction, batch.physics.masses
    assert len(np.unique(friction)) == 16
    assert FRICTION_RANGE[0] <= friction.min() and friction.max() <= FRICTION_RANGE[1]
    scale = masses / batch.physics.nominal_mass
    assert MASS_SCALE_RANGE[0] <= scale.min() and scale.max() <= MASS_SCALE_RANGE[1]
    # The solver's constants follow the masses (set_const): walker 5's model weighs its own.
    model = batch.physics.model_of(5)
    assert model.body_subtreemass[1] == pytest.approx(masses[5].sum())
    nominal = WalkerBatch(2, seed=3, vary_physics=False)
    nominal.reset()
    assert (nominal.physics.friction == nominal.physics.nominal_friction).all()


def test_threads_do_not_change_the_result():
    runs = []
    for threads in (1, 2):
        batch = WalkerBatch(40, seed=4, num_threads=threads)
        batch.reset()
        rng = np.random.default_rng(0)
        for _ in range(10):
            batch.step(rng.integers(4, size=40))
        runs.append(batch.physics.state.copy())
    assert np.array_equal(runs[0], runs[1])
    with pytest.raises(ValueError, match="num_threads"):
        WalkerPhysics(2, 0.5, num_threads=-1)
    with pytest.raises(ValueError, match="control_dt"):
        WalkerPhysics(2, 0.123)


def test_estimated_model_has_the_cartoons_rewards_and_policy_iteration_walks():
    batch = WalkerBatch(32, seed=5)
    counts = count_transitions(batch, steps=60, seed=0)
    # The legs end each action at their targets: the abstraction is faithful.
    assert counts.agreement > 0.95
    mdp = finite_mdp_from_counts(counts)
    # estimate_finite_mdp is that pipeline, on a TorchRL env as on the numpy batch.
    same = estimate_finite_mdp(WalkerEnv(32, seed=5), steps=60, seed=0)
    assert np.array_equal(same.P, mdp.P) and np.array_equal(same.R, mdp.R)
    assert mdp.terminal[FALLEN] and mdp.n_states == 17 and mdp.start[0] == 1.0
    R, fall = mdp.expected_reward, mdp.P[:, :, FALLEN]
    # The cartoon's strokes earn about +10, lifting the only standing leg is a fall (-10).
    assert R[7, 1] > 7 and R[13, 3] > 7
    assert fall[1, 2] > 0.9 and fall[4, 0] > 0.9 and R[1, 2] < -8
    # Pushing the standing leg forward while the other is up moves the walker back.
    assert R[4, 1] < -5 and R[1, 3] < -5
    # Where physics differs: the cartoon's "drag" 3 -> 0 (right leg back, both feet down) is a
    # stroke here, since the left foot, unloaded as the torso passes over the right one, slides.
    assert R[3, 1] > 7
    policy = policy_iteration(mdp, 0.9).policy
    _, cycle = gait_cycle(mdp, policy, start=0)
    assert cycle and FALLEN not in cycle
    assert mdp.expected_reward[cycle, policy[cycle]].mean() > 1.5
    # The gait walks in physics too.
    walker = WalkerBatch(4, seed=6, start_state=cycle[0])
    walker.reset()
    start = walker.torso_x
    _, ended = walk(walker, [*cycle[1:], cycle[0]], 4 * len(cycle))
    assert not ended.any() and (walker.torso_x - start > 0.5).all()


def test_estimation_refuses_what_it_cannot_count():
    with pytest.raises(ValueError, match="continuous"):
        estimate_finite_mdp(WalkerBatch(2, continuous=True), steps=5)
    with pytest.raises(ValueError, match="steps"):
        estimate_finite_mdp(WalkerBatch(2), steps=0)


@pytest.mark.parametrize("continuous", [False, True])
def test_random_actions_keep_the_simulation_finite_and_warning_free(continuous):
    # A short soak (a 192,000-step one, both kinds of action, gave 0 non-finite values, 0
    # MuJoCo warnings and |qvel| under 4.5).
    batch = WalkerBatch(64, continuous=continuous, seed=9)
    batch.reset()
    rng = np.random.default_rng(0)
    for _ in range(40):
        action = rng.uniform(-1, 1, (64, 4)) if continuous else rng.integers(4, size=64)
        result = batch.step(action)
        assert np.isfinite(result.observation).all() and np.isfinite(result.reward).all()
        done = result.terminated | result.truncated
        batch.reset(np.flatnonzero(done))
    assert batch.physics.warnings == 0
    assert np.abs(batch.physics.qvel).max() < 10.0
