"""WalkerEnv (batched TorchRL) and WalkerGymEnv: specs, checkers, seeding, batching, rewards,
resets, errors, frames, Stable-Baselines3."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

import rlpipe  # noqa: F401  (registers the ids)
from rlpipe.envs import WalkerEnv, WalkerGymEnv
from rlpipe.envs.seeding import member_seeds
from rlpipe.envs.walker import GYM_IDS

STEPS = 40


def random_policy(env: WalkerEnv, seed: int):
    """Seeded random actions, the same sequence per walker whatever the batch size."""
    rngs = [np.random.default_rng(seed + i) for i in range(env.batch_size[0])]

    def policy(td: TensorDict) -> TensorDict:
        if env.continuous:
            action = np.stack([rng.uniform(-1, 1, 4) for rng in rngs]).astype(np.float32)
        else:
            action = np.array([rng.integers(4) for rng in rngs])
        td["action"] = torch.from_numpy(action)
        return td

    return policy


@pytest.mark.parametrize("continuous", [False, True])
@pytest.mark.parametrize("observation", ["joints", "index"])
@pytest.mark.parametrize("components", [False, True])
def test_check_env_specs(continuous, observation, components):
    env = WalkerEnv(3, continuous, observation, seed=0, reward_components=components, max_steps=5)
    check_env_specs(env)
    obs = env.observation_spec["observation"]
    assert obs.shape == ((3, 19) if observation == "joints" else (3,))
    assert env.observation_spec["state"].dtype == torch.int64


@pytest.mark.parametrize("gym_id", list(GYM_IDS))
@pytest.mark.parametrize("observation", ["joints", "index"])
def test_gymnasium_env_checker(gym_id, observation):
    env = gym.make(gym_id, observation=observation)
    check_env(env.unwrapped, skip_render_check=True)
    continuous = GYM_IDS[gym_id].get("continuous", False)
    assert isinstance(env.action_space, gym.spaces.Box) == continuous
    assert isinstance(env.observation_space, gym.spaces.Discrete) == (observation == "index")
    # The env truncates at max_steps itself: no second time limit from the registration.
    assert env.spec.max_episode_steps is None


@pytest.mark.parametrize("continuous", [False, True])
def test_same_seed_same_trajectory_and_other_seeds_differ(continuous):
    runs = []
    for by_constructor in (True, False):
        env = WalkerEnv(4, continuous, seed=7 if by_constructor else None)
        if not by_constructor:
            env.set_seed(7)
        runs.append(env.rollout(STEPS, random_policy(env, 11), break_when_any_done=False))
    for key in (("next", "observation"), ("next", "reward"), ("next", "done")):
        assert torch.equal(runs[0][key], runs[1][key]), key
    other = WalkerEnv(4, continuous, seed=8)
    moved = other.rollout(STEPS, random_policy(other, 11), break_when_any_done=False)
    assert not torch.equal(runs[0]["observation"][:, 0], moved["observation"][:, 0])
    assert not torch.equal(runs[0]["next", "reward"], moved["next", "reward"])


def test_walker_i_of_a_batch_is_a_single_env_seeded_with_its_stream():
    seed, n = 100, 3
    # A short time limit, so that every walker goes through partial resets (falls add more).
    batched = WalkerEnv(n, seed=seed, max_steps=12)
    together = batched.rollout(STEPS, random_policy(batched, 50), break_when_any_done=False)
    assert together["next", "done"].sum() >= 2 * n, "the comparison must span partial resets"
    for i in range(n):
        single = WalkerEnv(1, seed=[member_seeds(seed, n)[i]], max_steps=12)
        alone = single.rollout(STEPS, random_policy(single, 50 + i), break_when_any_done=False)
        for key in (("next", "observation"), ("next", "reward"), ("next", "done")):
            assert torch.equal(together[key][i], alone[key][0]), (i, key)


def test_envs_of_neighbouring_seeds_share_no_walker():
    batches = [WalkerEnv(8, seed=s).batch for s in (0, 1)]
    for batch in batches:
        batch.reset()
    assert not set(batches[0].physics.friction) & set(batches[1].physics.friction)


def test_reward_is_the_sum_of_its_components_and_falls_end_episodes():
    env = WalkerEnv(8, seed=2, reward_components=True)
    td = env.rollout(STEPS, random_policy(env, 2), break_when_any_done=False)
    nxt = td["next"]
    total = sum(nxt["reward_components", name] for name in env.component_names)
    torch.testing.assert_close(nxt["reward"], total, rtol=1e-6, atol=1e-5)
    fell = nxt["reward_components", "fall"] < 0
    assert fell.any(), "random toggles lift both legs now and then"
    assert torch.equal(fell, nxt["terminated"])
    assert torch.equal(nxt["done"], nxt["terminated"] | nxt["truncated"])
    assert (nxt["reward_components", "progress"] > 5).any()  # some strokes, too
    gym_env = WalkerGymEnv()
    gym_env.reset(seed=0)
    for action in (0, 1, 0, 2, 1):  # up, forward, down, left up, stroke
        _, reward, terminated, _, info = gym_env.step(action)
        assert sum(info["reward_components"].values()) == pytest.approx(reward, abs=1e-5)
        assert not terminated
    assert reward > 5 and info["state"] == 4 and info["x"] > 0.15


def test_gym_episode_is_walker_0_of_a_torchrl_env_with_the_same_seed():
    gym_env = WalkerGymEnv(observation="index")
    obs, info = gym_env.reset(seed=21)
    torch_env = WalkerEnv(1, observation="index", seed=21)
    td = torch_env.reset()
    assert obs == td["observation"].item() == info["state"] == 0
    rng = np.random.default_rng(0)
    for _ in range(STEPS):
        action = int(rng.integers(4))
        obs, reward, terminated, truncated, _ = gym_env.step(action)
        td["action"] = torch.tensor([action])
        td = torch_env.step(td)
        assert obs == td["next", "observation"].item()
        assert reward == td["next", "reward"].item()
        if terminated or truncated:
            break
        td = torch_env.step_mdp(td)


def test_partial_reset_only_touches_the_masked_walkers():
    env = WalkerEnv(4, seed=3)
    td = env.reset()
    for action in (0, 1):  # right leg up and forward: no fall
        td["action"] = torch.full((4,), action)
        td = env.step_mdp(env.step(td))
    before = td["observation"].clone()
    td["_reset"] = torch.tensor([[True], [False], [True], [False]])
    after = env.reset(td)["observation"]
    assert torch.equal(after[1], before[1]) and torch.equal(after[3], before[3])
    assert not torch.equal(after[0], before[0]) and not torch.equal(after[2], before[2])
    assert env.batch.steps.tolist() == [0, 2, 0, 2]
    assert env.batch.state.tolist() == [0, 2, 0, 2]


def test_time_limit_truncates_outside_the_physics():
    env = WalkerEnv(2, seed=0, max_steps=6)
    td = env.reset()
    for t in range(6):
        td["action"] = torch.tensor([t % 2, t % 2])  # up, forward, down, back, ...: never falls
        td = env.step(td)
        truncated = td["next", "truncated"]
        assert truncated.all() if t == 5 else not truncated.any()
        td = env.step_mdp(td)
    assert not td["terminated"].any()


def test_restored_generator_states_continue_the_episode_stream():
    env = WalkerEnv(3, seed=5, max_steps=4)
    env.rollout(10, break_when_any_done=False)
    saved = env.generator_states()
    following = env.reset()["observation"]
    fresh = WalkerEnv(3, seed=5, max_steps=4)
    first = fresh.reset()["observation"]
    fresh.set_generator_states(saved)
    assert torch.equal(fresh.reset()["observation"], following)
    assert not torch.equal(following, first)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"observation": "pixels"}, "observation"),
        ({"continuous": "yes"}, "continuous"),
        ({"num_envs": 0}, "num_envs"),
        ({"max_steps": 0}, "max_steps"),
        ({"start_state": 5}, "start_state"),  # both legs up
        ({"start_state": 16}, "start_state"),
        ({"vary_physics": 1}, "vary_physics"),
        ({"reward_components": "no"}, "reward_components"),
        ({"num_threads": -1}, "num_threads"),
        ({"seed": "x"}, "seed"),
        ({"gravity": -9.81}, "gravity"),  # not an option of the walker
    ],
)
def test_bad_arguments_raise_one_clear_line(kwargs, name):
    with pytest.raises(ValueError, match=name) as info:
        WalkerEnv(**{"num_envs": 2, **kwargs})
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("continuous", "action"),
    [
        (False, [0, 4]),  # out of range
        (False, [0, -1]),
        (False, [[0], [1]]),  # wrong shape
        (False, [0.0, 1.0]),  # wrong dtype
        (True, [[0.0, 0.0, 0.0, 1.5], [0.0] * 4]),
        (True, [[np.nan, 0.0, 0.0, 0.0], [0.0] * 4]),
        (True, [[0.0, 0.0], [0.0, 0.0]]),
        (True, [[0, 1, 0, 1], [1, 0, 1, 0]]),  # integers
    ],
)
def test_bad_actions_raise_one_clear_line(continuous, action):
    env = WalkerEnv(2, continuous, seed=0)
    env.reset()
    with pytest.raises(ValueError, match="action") as info:
        env.batch.step(np.array(action))
    assert "\n" not in str(info.value)


def test_render_shows_the_walker():
    env = WalkerEnv(2, seed=0)
    env.reset()
    frame = env.render(1)
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
    white = (frame > 200).all(axis=2)  # the torso and the right leg
    rows, columns = np.nonzero(white)
    assert white.sum() > 2000
    assert abs(columns.mean() - 320) < 80  # the camera follows the walker
    with pytest.raises(ValueError, match="index"):
        env.render(2)
    gym_frame = gym.make("rlpipe/Walker-v0", render_mode="rgb_array")
    gym_frame.reset(seed=0)
    assert gym_frame.render().shape == (480, 640, 3)


def test_stable_baselines3_trains_on_the_walker():
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    for gym_id in GYM_IDS:
        sb3_check_env(gym.make(gym_id), warn=True)
    model = sb3.PPO("MlpPolicy", gym.make("rlpipe/Walker-v0"), n_steps=128, batch_size=64, seed=0)
    model.learn(total_timesteps=256)
    assert model.num_timesteps == 256
    action, _ = model.predict(np.zeros(19, dtype=np.float32), deterministic=True)
    assert 0 <= int(action) < 4
