"""LanderGymEnv: Gymnasium's checker, registrations, info, parity with LanderEnv, SB3."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

import rlpipe  # noqa: F401  (registers the ids)
from rlpipe.envs import LanderEnv, LanderGymEnv

GYM_IDS = {
    "rlpipe/Lander-v0": ("land", False),
    "rlpipe/LanderContinuous-v0": ("land", True),
    "rlpipe/LanderDirect-v0": ("direct_landing", False),
    "rlpipe/LanderStable-v0": ("stable_control", False),
}


@pytest.mark.parametrize("gym_id", list(GYM_IDS))
def test_gymnasium_env_checker(gym_id):
    env = gym.make(gym_id)
    check_env(env.unwrapped, skip_render_check=True)  # rendering: the test below
    task, continuous = GYM_IDS[gym_id]
    assert env.unwrapped.batch.task.name == task
    assert isinstance(env.action_space, gym.spaces.Box) == continuous
    # The env truncates at max_steps itself: no second time limit from the registration.
    assert env.spec.max_episode_steps is None


def test_truncation_and_info():
    env = gym.make("rlpipe/LanderStable-v0", max_steps=25)
    obs, info = env.reset(seed=0)
    assert env.observation_space.shape == obs.shape and obs.dtype == np.float32
    for _ in range(25):
        obs, reward, terminated, truncated, info = env.step(0)
        components = info["reward_components"]
        assert set(components) == {"boundary", "heading", "vertical_speed", "time", "outcome"}
        assert sum(components.values()) == pytest.approx(reward, rel=1e-5, abs=1e-4)
        assert isinstance(info["success"], bool) and info["fuel_used"] == 0.0
        if terminated:
            break
    assert truncated or terminated
    assert not info["success"]  # never throttling up, it cannot be hovering upright and slow


def test_gym_episode_is_lander_0_of_a_torchrl_env_with_the_same_seed():
    gym_env = LanderGymEnv(task="land")
    obs, _ = gym_env.reset(seed=21)
    torch_env = LanderEnv(num_envs=1, seed=21)
    td = torch_env.reset()
    assert np.array_equal(obs, td["observation"][0].numpy())
    rng = np.random.default_rng(0)
    for _ in range(150):
        action = int(rng.integers(4))
        obs, reward, terminated, truncated, _ = gym_env.step(action)
        td["action"] = torch.tensor([action])
        td = torch_env.step(td)
        assert np.array_equal(obs, td["next", "observation"][0].numpy())
        assert reward == pytest.approx(td["next", "reward"].item(), abs=0.0)
        if terminated or truncated:
            break
        td = torch_env.step_mdp(td)


def test_invalid_gym_actions_raise():
    env = LanderGymEnv()
    env.reset(seed=0)
    for bad in (4, -1, 1.5, np.array([1, 2])):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
    continuous = LanderGymEnv(continuous=True)
    continuous.reset(seed=0)
    for bad in (np.array([2.0, 0.0]), np.array([np.nan, 0.0]), np.array([0.0]), 1):
        with pytest.raises(ValueError, match="action"):
            continuous.step(bad)


@pytest.mark.parametrize("gym_id", list(GYM_IDS))
def test_gymnasium_env_checker_renders(gym_id, renderer):
    check_env(gym.make(gym_id, render_mode="rgb_array").unwrapped, skip_render_check=False)


def test_render_rgb_array(renderer):
    env = gym.make("rlpipe/Lander-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(2)
    frame = env.render()
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
    flame = (frame[..., 0] > 200) & (frame[..., 1] > 100) & (frame[..., 1] < 180)
    assert flame.any()  # the main engine fired on the last step


def test_stable_baselines3_accepts_the_env():
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    for gym_id in GYM_IDS:
        sb3_check_env(gym.make(gym_id), warn=True)
    model = sb3.PPO("MlpPolicy", gym.make("rlpipe/Lander-v0"), n_steps=64, batch_size=32, seed=0)
    model.learn(total_timesteps=128)
    action, _ = model.predict(np.zeros(8, dtype=np.float32), deterministic=True)
    assert 0 <= int(action) < 4
