"""The tasks are solvable and their rewards make sense: scripted controllers succeed.

100 seeded episodes run at once in one batched env (lander i draws stream i of seed 0). The
paper tasks' controllers were tuned on other seeds (1000-5000), so these episodes are held out;
the land controller is Gymnasium's own heuristic, untuned, held to its Box2D scores.
"""

from __future__ import annotations

from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.box2d.lunar_lander import heuristic as gym_heuristic

from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.heuristic import heuristic_action

EPISODES = 100
#: Episodes per simulator in the parity test: returns spread by about 100, so a mean over 100
#: episodes has a standard error of 10 (the tolerance is about 24), over 300 of 6.
PARITY_EPISODES = 300


def run_heuristic(
    task: str, continuous: bool = False, episodes: int = EPISODES, **options
) -> dict[str, np.ndarray]:
    """One episode per lander under the task's scripted controller."""
    batch = LanderBatch(episodes, task, continuous=continuous, seed=0, **options)
    observation = batch.reset()
    done = np.zeros(episodes, dtype=bool)
    returns = np.zeros(episodes)
    success = np.zeros(episodes, dtype=bool)
    terminal_components = np.zeros((episodes, len(batch.task.component_names)))
    while not done.all():
        result = batch.step(heuristic_action(observation, task, continuous))
        returns += np.where(done, 0.0, result.reward)
        ending = ~done & (result.terminated | result.truncated)
        success |= ending & result.success
        terminal_components[ending] = result.components[ending]
        done |= ending
        observation = result.observation
    batch.close()
    return {"returns": returns, "success": success, "terminal": terminal_components}


def box2d_heuristic_returns(continuous: bool, episodes: int) -> np.ndarray:
    """Gymnasium's heuristic on Gymnasium's own LunarLander-v3 (Box2D), seeds 0..episodes-1."""
    env = gym.make("LunarLander-v3", continuous=continuous)
    returns = np.zeros(episodes)
    for seed in range(episodes):
        observation, _ = env.reset(seed=seed)
        done = False
        while not done:
            observation, reward, terminated, truncated, _ = env.step(
                gym_heuristic(env, observation)
            )
            returns[seed] += reward
            done = terminated or truncated
    env.close()
    return returns


def test_land_controller_is_gymnasiums_heuristic():
    """heuristic_action("land") is gymnasium.envs.box2d.lunar_lander.heuristic, vectorized: the
    same discrete actions on 20,000 observations, the same throttles up to float32 rounding
    (Gymnasium computes in the observation's float32, the vectorized one in float64)."""
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1.5, 1.5, size=(20_000, 8)).astype(np.float32)
    obs[:, 6:] = rng.integers(0, 2, size=(20_000, 2))
    for continuous in (False, True):
        env = SimpleNamespace(unwrapped=SimpleNamespace(continuous=continuous))
        expected = np.array([gym_heuristic(env, row) for row in obs])
        actions = heuristic_action(obs, "land", continuous)
        if continuous:
            np.testing.assert_allclose(actions, expected, atol=1e-5)
        else:
            np.testing.assert_array_equal(actions, expected)


@pytest.mark.parametrize("continuous", [False, True])
def test_gymnasiums_heuristic_scores_as_on_box2d(continuous):
    """The parity of issue 19 (bench/heuristic_parity.py measures it on 1000 seeds): the same
    controller's mean return within 10 % of its Box2D mean, its share of episodes >= 200 within
    10 points (PARITY_EPISODES each; the two simulators' seeds draw unrelated episodes, so
    the comparison is between samples)."""
    out = run_heuristic("land", continuous, episodes=PARITY_EPISODES)
    box2d = box2d_heuristic_returns(continuous, PARITY_EPISODES)
    assert out["returns"].mean() >= 0.9 * box2d.mean()
    assert abs((out["returns"] >= 200).mean() - (box2d >= 200).mean()) <= 0.1
    # Landing episodes end on the +100 "rest" reward.
    rest = out["terminal"][:, 5]
    assert out["success"].any() and np.all(rest[out["success"]] == 100.0)


def test_direct_landing_heuristic_touches_down_softly():
    out = run_heuristic("direct_landing")
    assert out["success"].mean() >= 0.9


def test_direct_landing_delta_rewards_telescope():
    plain = run_heuristic("direct_landing")
    delta = run_heuristic("direct_landing", delta_reward=True)
    # Same seeds, same controller: same episodes. The delta return is R_T - R_0, so a soft
    # touchdown (R_T high: close to the ground, slow, upright) scores well above a crash's.
    assert np.array_equal(plain["success"], delta["success"])
    assert np.all(np.isfinite(delta["returns"]))
    assert delta["returns"][delta["success"]].mean() > 0.0


def test_stable_control_heuristic_hovers_until_the_time_limit():
    out = run_heuristic("stable_control")
    assert out["success"].mean() >= 0.9
    # Near the centre, upright and slow, the per-step reward is positive: 3 sin(theta) dominates.
    assert out["returns"].mean() > 0.0


@pytest.mark.parametrize("task", ["direct_landing", "stable_control"])
def test_outcome_reward_pays_the_episode_end_by_its_verdict(task):
    """rlpipe's outcome_reward option: +R on a successful episode's last step, -R on a failed
    one's, nothing before; 0 by default (the paper's reward alone)."""
    plain = run_heuristic(task)
    paid = run_heuristic(task, outcome_reward=50.0, max_steps=200)
    outcome = paid["terminal"][:, -1]
    assert np.all(outcome[paid["success"]] == 50.0)
    assert np.all(outcome[~paid["success"]] == -50.0)
    assert np.all(plain["terminal"][:, -1] == 0.0)


@pytest.mark.parametrize("task", ["direct_landing", "stable_control"])
def test_time_penalty_costs_every_step_and_nothing_else(task):
    """rlpipe's time_penalty option: component "time" is -penalty on every step; the other
    components, the episode ends and the verdicts stay those of the plain task."""
    batch_plain = LanderBatch(8, task, seed=3)
    batch_paid = LanderBatch(8, task, seed=3, time_penalty=0.5)
    column = batch_paid.task.component_names.index("time")
    rng = np.random.default_rng(0)
    batch_plain.reset(), batch_paid.reset()
    for _ in range(50):
        action = rng.integers(0, batch_plain.task.num_actions, size=8)
        plain, paid = batch_plain.step(action), batch_paid.step(action)
        assert np.all(paid.components[:, column] == -0.5)
        assert np.all(plain.components[:, column] == 0.0)
        others = [i for i in range(paid.components.shape[1]) if i != column]
        np.testing.assert_array_equal(paid.components[:, others], plain.components[:, others])
        np.testing.assert_allclose(paid.reward, plain.reward - 0.5, atol=1e-5)
        np.testing.assert_array_equal(paid.terminated, plain.terminated)
    batch_plain.close(), batch_paid.close()


def test_landing_shaping_is_the_potential_difference_between_flying_steps():
    """rlpipe's landing_shaping option on direct landing: the "shaping" component is the change
    of the landing potential while flying, 0 on the episode's last step; the heuristic's soft
    landings gain potential (they end slower and lower than they start)."""
    weight = 10.0
    batch = LanderBatch(EPISODES, "direct_landing", seed=0, landing_shaping=weight)
    task = batch.task
    column = task.component_names.index("shaping")
    observation = batch.reset()
    start = task._potential.copy()
    assert np.all(start < 0.0)
    done = np.zeros(EPISODES, dtype=bool)
    total = np.zeros(EPISODES)
    success = np.zeros(EPISODES, dtype=bool)
    while not done.all():
        before = task._potential.copy()
        result = batch.step(heuristic_action(observation, "direct_landing"))
        ending = ~done & (result.terminated | result.truncated)
        flying = ~done & ~result.terminated
        shaping = result.components[:, column]
        np.testing.assert_allclose(shaping[flying], (task._potential - before)[flying], atol=1e-4)
        assert np.all(shaping[ending & result.terminated] == 0.0)
        total += np.where(done, 0.0, shaping)
        success |= ending & result.success
        done |= ending
        observation = result.observation
    batch.close()
    assert success.mean() >= 0.9
    assert total[success].mean() > 0.0
    plain = LanderBatch(4, "direct_landing", seed=0)
    plain.reset()
    assert np.all(plain.step(np.zeros(4, dtype=int)).components[:, column] == 0.0)
    plain.close()
