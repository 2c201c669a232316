"""Dynamic programming reproduces the texts' numbers; every tabular learner reaches the DP answer.

Expected values come from the texts (the lecture's Q-table, Sutton and Barto's grid tables, the
walker's gait) or from an exact linear solve, never from the code under test run twice.
"""

from __future__ import annotations

import numpy as np
import pytest

from rlpipe import tabular
from rlpipe.config import compose_run
from rlpipe.envs import CartoonWalker, GridWorld, MarsRover
from rlpipe.run import worlds
from rlpipe.tabular import learners as tl

LECTURE_Q_LEFT = [100, 50, 25, 12.5, 6.25, 40]
LECTURE_Q_RIGHT = [100, 12.5, 6.25, 10, 20, 40]
ALWAYS_LEFT_RETURNS = [100, 50, 25, 12.5, 6.25, 40]
ALWAYS_RIGHT_RETURNS = [100, 2.5, 5, 10, 20, 40]
GRID_OPTIMAL = [[0, -1, -2, -3], [-1, -2, -3, -2], [-2, -3, -2, -1], [-3, -2, -1, 0]]
GRID_RANDOM = [
    [0, -14, -20, -22],
    [-14, -18, -20, -20],
    [-20, -20, -18, -14],
    [-22, -20, -14, 0],
]  # row 2 as corrected in ../shared/seeds/README.md
FIGURE_4_1 = {  # Sutton and Barto, Figure 4.1: V_k of the random policy (first row, rounded)
    1: [0.0, -1.0, -1.0, -1.0],
    2: [0.0, -1.75, -2.0, -2.0],
    3: [0.0, -2.4375, -2.9375, -3.0],
}
WALKER_GAIT = [1, 2, 3, 7, 4, 8, 12, 13]


@pytest.mark.parametrize("solver", [tabular.value_iteration, tabular.q_value_iteration])
def test_mars_rover_q_table_is_the_lectures(solver):
    result = solver(MarsRover(), gamma=0.5)
    np.testing.assert_allclose(result.Q[:, 0], LECTURE_Q_LEFT)
    np.testing.assert_allclose(result.Q[:, 1], LECTURE_Q_RIGHT)
    assert result.policy[1:5].tolist() == [0, 0, 0, 1]  # left, left, left, right


@pytest.mark.parametrize("method", ["sweep", "exact"])
def test_mars_rover_fixed_policies_give_the_lectures_returns(method):
    rover = MarsRover()
    left = tabular.policy_evaluation(rover, np.zeros(6, int), 0.5, method=method)
    right = tabular.policy_evaluation(rover, np.ones(6, int), 0.5, method=method)
    np.testing.assert_allclose(left.V, ALWAYS_LEFT_RETURNS, atol=1e-9)
    np.testing.assert_allclose(right.V, ALWAYS_RIGHT_RETURNS, atol=1e-9)


def test_misstep_rover_satisfies_the_stochastic_bellman_equation():
    """Q(s, a) = R(s) + 0.5 (0.9 max Q(intended) + 0.1 max Q(other)), written out by hand."""
    Q = tabular.value_iteration(MarsRover(misstep_prob=0.1), gamma=0.5).Q
    V, R = Q.max(axis=1), [100, 0, 0, 0, 0, 40]
    for s in range(1, 5):
        assert Q[s, 0] == pytest.approx(R[s] + 0.5 * (0.9 * V[s - 1] + 0.1 * V[s + 1]))
        assert Q[s, 1] == pytest.approx(R[s] + 0.5 * (0.9 * V[s + 1] + 0.1 * V[s - 1]))
    assert Q[0].tolist() == [100, 100] and Q[5].tolist() == [40, 40]


def test_grid_world_tables_are_sutton_and_bartos():
    grid = GridWorld()
    for result in (
        tabular.value_iteration(grid, 1.0),
        tabular.q_value_iteration(grid, 1.0),
        tabular.policy_iteration(grid, 1.0),
    ):
        np.testing.assert_allclose(result.V.reshape(4, 4), GRID_OPTIMAL, atol=1e-9)
    random = tabular.uniform_policy(grid)
    for method in ("sweep", "exact"):
        V = tabular.policy_evaluation(grid, random, 1.0, method=method, tol=1e-12).V
        np.testing.assert_allclose(V.reshape(4, 4), GRID_RANDOM, atol=1e-6)


def test_iterative_policy_evaluation_passes_through_figure_4_1():
    grid = GridWorld()
    result = tabular.policy_evaluation(grid, tabular.uniform_policy(grid), 1.0, record=True)
    for k, first_row in FIGURE_4_1.items():
        np.testing.assert_allclose(result.history[k][:4], first_row)


def test_sweep_agrees_with_the_exact_linear_solve_on_every_world():
    for world, gamma in ((MarsRover(0.1), 0.5), (GridWorld(), 1.0), (CartoonWalker(), 0.9)):
        pi = tabular.uniform_policy(world)
        sweep = tabular.policy_evaluation(world, pi, gamma, tol=1e-12).V
        exact = tabular.policy_evaluation(world, pi, gamma, method="exact").V
        np.testing.assert_allclose(sweep, exact, atol=1e-8)


@pytest.mark.parametrize("sweeps", [1, None], ids=["lecture-switch", "howard"])
def test_policy_iteration_finds_the_walking_gait(sweeps):
    walker = CartoonWalker()
    result = tabular.policy_iteration(walker, 0.9, evaluation_sweeps=sweeps)
    trans, state, path = walker.P.argmax(axis=2), 0, []
    for _ in range(16):
        state = trans[state, result.policy[state]]
        path.append(int(state))
    assert path[:8] == WALKER_GAIT and path[8:] == WALKER_GAIT
    strokes = sum(walker.R[s, result.policy[s], 0] > 0 for s in WALKER_GAIT)
    assert strokes == 2
    # The gait's value solves V = r + 0.9 V(next) around the 8-cycle: 20 per cycle, discounted.
    cycle_rewards = [walker.R[s, result.policy[s], 0] for s in WALKER_GAIT]
    v1 = sum(r * 0.9**t for t, r in enumerate(cycle_rewards)) / (1 - 0.9**8)
    assert result.V[1] == pytest.approx(v1, rel=1e-6)


BASE = {
    "rover": "mars_rover_q_learning",
    "rover_misstep": "mars_rover_misstep_q_learning",
    "grid": "gridworld_q_learning",
}
ON_POLICY = ["algo.epsilon_end=0.2", "algo.epsilon_decay_frames=5000"]
GRID_LONG = ["env.num_envs=32", "collector.total_frames=150000"]
# (learner, world): overrides and the tolerance on max |table - DP table| / max |DP table|
LEARNING = {
    ("q_learning", "rover"): ([], 0.01),
    ("q_learning", "rover_misstep"): (["collector.total_frames=20000"], 0.03),
    ("q_learning", "grid"): (["collector.total_frames=20000"], 0.01),
    ("sarsa", "rover"): (ON_POLICY + ["algo.lr=0.5", "algo.lr_exponent=0.5"], 0.03),
    ("sarsa", "rover_misstep"): (ON_POLICY + ["collector.total_frames=20000"], 0.05),
    ("sarsa", "grid"): (ON_POLICY + GRID_LONG + ["algo.lr=0.02"], 0.06),
    ("sarsa_lambda", "rover"): (ON_POLICY + ["algo.lr=0.5", "algo.lr_exponent=0.5"], 0.03),
    ("sarsa_lambda", "rover_misstep"): (ON_POLICY + ["collector.total_frames=20000"], 0.05),
    ("sarsa_lambda", "grid"): (
        ON_POLICY + GRID_LONG + ["algo.lr=0.02", "algo.lambda_=0.5", "algo.trace=replacing"],
        0.06,
    ),
    ("mc_control", "rover"): (ON_POLICY + ["algo.lr=1", "algo.lr_exponent=0.7"], 0.03),
    ("mc_control", "rover_misstep"): (ON_POLICY + ["collector.total_frames=20000"], 0.05),
    ("mc_control", "grid"): (
        GRID_LONG
        + ["algo.epsilon_start=0.2", "algo.epsilon_end=0.2", "algo.lr=1", "algo.lr_exponent=0.7"],
        0.08,
    ),
    ("td0", "rover"): (["algo.lr=1", "algo.lr_exponent=0.7"], 0.02),
    ("td0", "rover_misstep"): (["collector.total_frames=20000"], 0.02),
    ("td0", "grid"): (GRID_LONG + ["algo.lr=1", "algo.lr_exponent=0.6"], 0.04),
}


@pytest.mark.parametrize(("learner", "world"), LEARNING, ids=[f"{a}-{w}" for a, w in LEARNING])
def test_learner_reaches_the_dp_answer(learner, world):
    overrides, tolerance = LEARNING[(learner, world)]
    cfg = compose_run([f"experiment={BASE[world]}", f"algo={learner}", *overrides]).cfg
    mdp = worlds.finite_world(cfg.env)
    ref = tl.reference(cfg, mdp)
    env = worlds.make_env(cfg.env, seed=cfg.seed)
    agent = tl.make_learner(cfg.algo, mdp.n_states, mdp.n_actions, cfg.seed, ref.policy_table)
    for _ in agent.learn(env, cfg.collector.total_frames, 0, cfg.collector.total_frames, ref):
        pass
    result = agent.result()
    Q_ref, V_ref = ref.target(result)
    if learner == "td0":
        error = np.abs(result.V - V_ref).max() / np.abs(V_ref).max()
    else:
        chosen = ref.Q_star[np.arange(mdp.n_states), result.policy]
        assert np.all(chosen >= ref.V_star - 1e-6), "greedy policy is not optimal"
        finite = np.isfinite(Q_ref)
        error = np.abs(result.Q - Q_ref)[finite].max() / np.abs(Q_ref[finite]).max()
    assert error <= tolerance, f"relative error {error:.4f} > {tolerance}"
