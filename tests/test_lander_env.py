"""LanderEnv, the batched TorchRL env: specs, seeding, batching, rewards, resets, errors, frames."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from rlpipe.envs import LANDER_TASKS, LanderEnv
from rlpipe.envs.lander.heuristic import heuristic_action
from rlpipe.envs.seeding import member_seeds


def heuristic_policy(env: LanderEnv):
    """A deterministic TorchRL policy: the task's scripted controller."""

    def policy(td: TensorDict) -> TensorDict:
        action = heuristic_action(td["observation"].numpy(), env.task_name, env.continuous)
        td["action"] = torch.from_numpy(np.asarray(action))
        return td

    return policy


def random_policy(env: LanderEnv, seed: int):
    """Seeded random actions, the same sequence per lander whatever the batch size."""
    rngs = [np.random.default_rng(seed + i) for i in range(env.batch_size[0])]

    def policy(td: TensorDict) -> TensorDict:
        if env.continuous:
            action = np.stack([rng.uniform(-1, 1, 2) for rng in rngs]).astype(np.float32)
        else:
            action = np.array([rng.integers(env.action_spec.space.n) for rng in rngs])
        td["action"] = torch.from_numpy(action)
        return td

    return policy


@pytest.mark.parametrize("task", list(LANDER_TASKS))
@pytest.mark.parametrize("continuous", [False, True])
@pytest.mark.parametrize("components", [False, True])
def test_check_env_specs(task, continuous, components):
    env = LanderEnv(
        num_envs=3, task=task, continuous=continuous, seed=0, reward_components=components
    )
    check_env_specs(env)
    assert env.observation_spec["observation"].shape == (3, len(env.observation_names))


def test_reward_components_are_opt_in_and_change_nothing_else():
    env = LanderEnv(num_envs=2, seed=0)
    td = env.rollout(50, random_policy(env, 1), break_when_any_done=False)
    assert "success" in td["next"] and "reward_components" not in td["next"]
    full_env = LanderEnv(num_envs=2, seed=0, reward_components=True)
    full = full_env.rollout(50, random_policy(full_env, 1), break_when_any_done=False)
    assert "reward_components" in full["next"]
    for key in ("observation", "reward", "done", "success"):
        assert torch.equal(td["next", key], full["next", key])
    with pytest.raises(ValueError, match="reward_components"):
        LanderEnv(num_envs=2, reward_components="no")


def test_contract_keys_shapes_and_dtypes():
    env = LanderEnv(num_envs=5, seed=1, reward_components=True)
    td = env.rollout(20, break_when_any_done=False)
    nxt = td["next"]
    assert td["action"].dtype == torch.int64 and td["action"].shape == (5, 20)
    assert nxt["observation"].dtype == torch.float32 and nxt["observation"].shape == (5, 20, 8)
    for key in ("done", "terminated", "truncated", "success"):
        assert nxt[key].dtype == torch.bool and nxt[key].shape == (5, 20, 1)
    # Complete done entries, step and reset alike: LanderEnv skips TorchRL's completion pass.
    assert torch.equal(nxt["done"], nxt["terminated"] | nxt["truncated"])
    reset = env.reset()
    for key in ("done", "terminated", "truncated"):
        assert reset[key].dtype == torch.bool and reset[key].shape == (5, 1)
    assert nxt["reward"].dtype == torch.float32 and nxt["reward"].shape == (5, 20, 1)
    components = nxt["reward_components"]
    assert sorted(components.keys()) == sorted(env.component_names)
    for name in env.component_names:
        assert components[name].dtype == torch.float32 and components[name].shape == (5, 20, 1)


@pytest.mark.parametrize("task", list(LANDER_TASKS))
def test_reward_is_the_sum_of_its_components(task):
    env = LanderEnv(num_envs=16, task=task, seed=2, reward_components=True)
    td = env.rollout(300, random_policy(env, 2), break_when_any_done=False)
    nxt = td["next"]
    total = sum(nxt["reward_components", name] for name in env.component_names)
    torch.testing.assert_close(nxt["reward"], total, rtol=1e-5, atol=1e-4)
    assert nxt["done"].any(), "episodes should have ended (and reset) within 300 random steps"


def test_same_seed_same_trajectory():
    runs = []
    for by_constructor in (True, False):
        env = LanderEnv(num_envs=4, seed=7) if by_constructor else LanderEnv(num_envs=4)
        if not by_constructor:
            env.set_seed(7)  # the same as seeding at construction
        runs.append(env.rollout(200, random_policy(env, 11), break_when_any_done=False))
    assert torch.equal(runs[0]["next", "observation"], runs[1]["next", "observation"])
    assert torch.equal(runs[0]["next", "reward"], runs[1]["next", "reward"])
    other = LanderEnv(num_envs=4, seed=8).rollout(200, break_when_any_done=False)
    assert not torch.equal(runs[0]["observation"][:, 0], other["observation"][:, 0])


@pytest.mark.parametrize("task", list(LANDER_TASKS))
def test_lander_i_of_a_batch_is_a_single_env_seeded_with_its_stream(task):
    seed, n, steps = 100, 4, 300
    # A short time limit so that every lander goes through several (partial) resets.
    batched = LanderEnv(num_envs=n, task=task, seed=seed, max_steps=80)
    together = batched.rollout(steps, random_policy(batched, 50), break_when_any_done=False)
    assert together["next", "done"].sum() >= 3 * n, "the comparison must span partial resets"
    for i in range(n):
        stream = member_seeds(seed, n)[i]
        single = LanderEnv(num_envs=1, task=task, seed=[stream], max_steps=80)
        alone = single.rollout(steps, random_policy(single, 50 + i), break_when_any_done=False)
        for key in (("next", "observation"), ("next", "reward"), ("next", "done")):
            assert torch.equal(together[key][i], alone[key][0]), (i, key)


def test_partial_reset_only_touches_the_masked_landers():
    env = LanderEnv(num_envs=4, seed=3)
    td = env.reset()
    for _ in range(10):
        td = env.step_mdp(env.step(env.rand_action(td)))
    before = td["observation"].clone()
    mask = torch.tensor([[True], [False], [True], [False]])
    td["_reset"] = mask
    after = env.reset(td)["observation"]
    assert torch.equal(after[1], before[1]) and torch.equal(after[3], before[3])
    assert not torch.equal(after[0], before[0]) and not torch.equal(after[2], before[2])
    assert np.all(env.batch.steps[[0, 2]] == 0) and np.all(env.batch.steps[[1, 3]] == 10)


def test_observations_stay_finite_under_random_actions_and_full_thrust_spins():
    # 10^5 random steps (100 landers x 1000 steps, resets included) ...
    env = LanderEnv(num_envs=100, seed=4)
    td = env.rollout(1000, random_policy(env, 4), break_when_any_done=False)
    assert torch.isfinite(td["next", "observation"]).all()
    assert torch.isfinite(td["next", "reward"]).all()
    # ... and full-thrust spins: main engine and one side engine flat out, both ways.
    spin = LanderEnv(num_envs=20, continuous=True, seed=5)

    def flat_out(td: TensorDict) -> TensorDict:
        side = torch.where(torch.arange(20) % 2 == 0, 1.0, -1.0)[:, None]
        td["action"] = torch.cat([torch.ones(20, 1), side], dim=1)
        return td

    spun = spin.rollout(1000, flat_out, break_when_any_done=False)
    assert torch.isfinite(spun["next", "observation"]).all()
    assert spun["next", "observation"][..., 5].abs().max() > 1.0  # it did spin


@pytest.mark.parametrize(
    "action",
    [
        np.array([0, 1, 4]),  # out of range
        np.array([0, -1, 2]),  # negative
        np.array([[0], [1], [2]]),  # wrong shape
        np.array([0.0, 1.0, 2.0]),  # wrong dtype
    ],
)
def test_invalid_discrete_actions_raise(action):
    env = LanderEnv(num_envs=3, seed=0)
    td = env.reset()
    td["action"] = torch.from_numpy(action)
    with pytest.raises(ValueError, match="action"):
        env.step(td)
    with pytest.raises(ValueError, match="action"):
        env.batch.step(action[:2])  # the numpy path checks the batch size too


@pytest.mark.parametrize(
    "action",
    [
        [[0.0, 1.5], [0.0, 0.0]],
        [[np.nan, 0.0], [0.0, 0.0]],
        [[0.0, 0.0, 0.0], [0, 0, 0]],
        [[0, 1], [1, 0]],
    ],
)
def test_invalid_continuous_actions_raise(action):
    env = LanderEnv(num_envs=2, continuous=True, seed=0)
    env.reset()
    with pytest.raises(ValueError, match="action"):
        env.batch.step(np.array(action))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"task": "hover"}, "task"),
        ({"gravity": 5.0}, "gravity"),
        ({"gravity": -13.0}, "gravity"),
        ({"task": "direct_landing", "gravity": -150.0}, "gravity"),
        ({"wind_power": -1.0}, "wind_power"),
        ({"turbulence_power": 3.0}, "turbulence_power"),
        ({"max_steps": 0}, "max_steps"),
        ({"enable_wind": "yes"}, "enable_wind"),
        ({"fuel_capacity": -2.0}, "fuel_capacity"),
        ({"delta_reward": True}, "delta_reward"),  # not an option of "land"
        ({"task": "stable_control", "delta_reward": 1}, "delta_reward"),
    ],
)
def test_invalid_options_raise_one_clear_line(kwargs, name):
    with pytest.raises(ValueError, match=name) as info:
        LanderEnv(num_envs=2, **kwargs)
    assert "\n" not in str(info.value)


def test_options_reach_the_physics():
    light = LanderEnv(num_envs=1, gravity=-5.0, seed=0)
    heavy = LanderEnv(num_envs=1, gravity=-11.0, seed=0)
    idle = torch.zeros(1, dtype=torch.int64)
    change = []
    for env in (light, heavy):
        td = env.reset()
        start = float(td["observation"][0, 3])
        for _ in range(20):
            td["action"] = idle
            td = env.step_mdp(env.step(td))
        change.append(env.batch.observation[0, 3] - start)
    # Same start; the heavier world gains downward speed faster (vy is observation entry 3).
    assert change[1] < change[0] < 0
    windy = LanderEnv(num_envs=1, enable_wind=True, wind_power=20.0, seed=0)
    calm = LanderEnv(num_envs=1, seed=0)
    for env in (windy, calm):
        td = env.reset()
        for _ in range(30):
            td["action"] = idle
            td = env.step_mdp(env.step(td))
    assert abs(windy.batch.observation[0, 2] - calm.batch.observation[0, 2]) > 0.01


def test_time_limit_truncates_outside_the_physics():
    env = LanderEnv(num_envs=2, task="stable_control", max_steps=30, seed=0)
    td = env.rollout(30, heuristic_policy(env), break_when_any_done=False)
    truncated = td["next", "truncated"][:, -1, 0]
    assert truncated.all() and not td["next", "terminated"].any()
    assert not td["next", "truncated"][:, :-1].any()


def test_render_frames_the_scene_with_pad_and_flags(renderer):
    env = LanderEnv(num_envs=2, seed=0)
    env.reset()
    frame = env.render(1)
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
    yellow = (frame[..., 0] > 150) & (frame[..., 1] > 150) & (frame[..., 2] < 80)
    assert yellow.sum() > 100  # the two flags
    columns = np.flatnonzero(yellow.any(axis=0))
    assert columns.min() < 300 < columns.max()  # one flag either side of the centre
    with pytest.raises(ValueError, match="index"):
        env.render(2)
    paper = LanderEnv(num_envs=1, task="direct_landing", seed=0)
    paper.reset()
    assert paper.render().shape == (500, 500, 3)


def test_envs_of_neighbouring_seeds_share_no_lander():
    """With ``seed + i`` per lander, seeds 0 and 1 started 15 of 16 landers identically."""
    starts = [LanderEnv(num_envs=16, seed=seed).reset()["observation"] for seed in (0, 1)]
    for i in range(16):
        for j in range(16):
            assert not torch.equal(starts[0][i], starts[1][j]), (i, j)


def test_restored_generator_states_continue_the_episode_stream():
    env = LanderEnv(num_envs=3, seed=5, max_steps=30)
    env.rollout(100, break_when_any_done=False)  # several episodes each
    saved = env.generator_states()
    following = env.reset()["observation"]
    fresh = LanderEnv(num_envs=3, seed=5, max_steps=30)
    first = fresh.reset()["observation"]
    fresh.set_generator_states(saved)
    assert torch.equal(fresh.reset()["observation"], following)
    assert not torch.equal(following, first), "a restored stream must not replay the first episode"
    with pytest.raises(ValueError, match="one per world"):
        fresh.set_generator_states(saved[:2])
