"""The finite worlds and their simulators: model validation, specs, determinism, dynamics."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from torchrl.envs.utils import check_env_specs

from rlpipe.envs import FINITE_WORLDS, CartoonWalker, FiniteMDP, GridWorld, MarsRover
from rlpipe.run.worlds import ENVS, FINITE_ENVS

WORLDS = {
    "MarsRover": MarsRover,
    "MarsRoverMisstep": lambda: MarsRover(0.1),
    "GridWorld": GridWorld,
    "CartoonWalker": CartoonWalker,
}


def _random_actions(env, steps, seed=0):
    gen = torch.Generator().manual_seed(seed)
    n = env.batch_size[0]
    return [torch.randint(0, env.action_spec.n, (n,), generator=gen) for _ in range(steps)]


@pytest.mark.parametrize("name", WORLDS)
@pytest.mark.parametrize("observation", ["one_hot", "index"])
def test_torchrl_specs(name, observation):
    check_env_specs(WORLDS[name]().torchrl_env(num_envs=4, observation=observation, seed=0))


@pytest.mark.parametrize("name", FINITE_WORLDS)
def test_gymnasium_checker_and_registration(name):
    env = gym.make(f"rlpipe/{name}-v0")
    check_env(env.unwrapped, skip_render_check=False)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert reward == pytest.approx(sum(info["reward_components"].values()))


@pytest.mark.parametrize("name", WORLDS)
def test_same_seed_same_trajectory_and_other_seed_differs(name):
    def rollout(seed):
        env = WORLDS[name]().torchrl_env(num_envs=8, seed=seed)
        td, states = env.reset(), []
        for action in _random_actions(env, 30):
            td.set("action", action)
            td, td = env.step_and_maybe_reset(td)
            states.append(td["state"].clone())
        return torch.stack(states)

    assert torch.equal(rollout(3), rollout(3))
    if name in ("MarsRoverMisstep", "GridWorld"):  # random dynamics or random starts
        assert not torch.equal(rollout(3), rollout(4))


@pytest.mark.parametrize("kind", ["torchrl", "gymnasium"])
def test_misstep_frequency_matches_the_model(kind):
    """Both simulators step the same P: from state 3 (index 2) 'left' goes right 10% of the time."""
    rover, n = MarsRover(misstep_prob=0.1, start_state=3), 20_000
    if kind == "torchrl":
        env = rover.torchrl_env(num_envs=n, seed=0)
        env.reset()
        out = env.step(env.reset().set("action", torch.zeros(n, dtype=torch.long)))
        moved_right = (out["next", "state"] == 3).float().mean().item()
    else:
        env = rover.gym_env()
        hits = 0
        env.reset(seed=0)
        for _ in range(n // 10):
            env.reset()
            hits += env.step(0)[4]["state"] == 3
        moved_right = hits / (n // 10)
        n //= 10
    sigma = np.sqrt(0.1 * 0.9 / n)
    assert abs(moved_right - 0.1) < 4 * sigma


def test_terminal_state_pays_its_reward_once_and_ends():
    env = MarsRover(start_state=2).torchrl_env(num_envs=1, seed=0, observation="index")
    td = env.reset()
    rewards, dones = [], []
    for _ in range(2):
        td.set("action", torch.tensor([0]))
        td = env.step(td)
        rewards.append(td["next", "reward"].item())
        dones.append(td["next", "done"].item())
        td = td["next"]
    assert rewards == [0.0, 100.0]  # R(2) from state 2, then R(1) once in the terminal state
    assert dones == [False, True]


def test_partial_reset_touches_only_finished_envs():
    env = MarsRover(start_state=2).torchrl_env(num_envs=2, seed=0)
    td = env.reset()
    td.set("action", torch.tensor([0, 1]))  # env 0 reaches state 1, env 1 goes to state 3
    td = env.step(td)["next"]
    td.set("action", torch.tensor([0, 1]))
    _, td_next = env.step_and_maybe_reset(td)
    # env 0 acted in the terminal state 1 and restarted at state 2 (index 1); env 1 went on.
    assert td_next["state"].tolist() == [1, 3]


GOOD_P = np.full((2, 2, 2), 0.5)
BAD_MDPS = [
    (dict(P=np.ones((2, 2)), R=np.zeros((2, 2))), "P has shape"),
    (dict(P=np.ones((2, 2, 3)) / 3, R=np.zeros((2, 2))), "P has shape"),
    (dict(P=GOOD_P * 1.2, R=np.zeros((2, 2))), "sums to 1.2"),
    (dict(P=np.where(np.eye(2)[None].repeat(2, 0) > 0, 1.5, -0.5), R=np.zeros((2, 2))), ">= 0"),
    (dict(P=GOOD_P, R=np.zeros((3, 2))), "R has shape"),
    (dict(P=GOOD_P, R=np.array([[0.0, np.nan], [0, 0]])), "NaN"),
    (dict(P=GOOD_P, R=[["a", "b"], ["c", "d"]]), "not numeric"),
    (dict(P=GOOD_P, R=np.zeros((2, 2)), terminal=[1, 0]), "terminal has shape"),
    (
        dict(P=GOOD_P, R=np.zeros((2, 2)), action_mask=np.array([[True, True], [False, False]])),
        "allows no action",
    ),
    (dict(P=GOOD_P, R=np.zeros((2, 2)), start=5), "start=5"),
    (dict(P=GOOD_P, R=np.zeros((2, 2)), start=[0.3, 0.3]), "distribution"),
]


@pytest.mark.parametrize(("kwargs", "words"), BAD_MDPS)
def test_malformed_mdp_arrays_are_refused(kwargs, words):
    with pytest.raises(ValueError, match="allowed") as err:
        FiniteMDP(**kwargs)
    assert words in str(err.value)


def test_masked_rows_need_not_sum_to_one_and_masked_actions_are_refused():
    P = GOOD_P.copy()
    P[1, 1] = 0.0  # action 1 is not available in state 1
    mask = np.array([[True, True], [True, False]])
    mdp = FiniteMDP(P, np.zeros((2, 2)), action_mask=mask, start=1)
    env = mdp.torchrl_env(num_envs=1, seed=0)
    td = env.reset()
    assert td["action_mask"].tolist() == [[True, False]]
    with pytest.raises(ValueError, match="masked"):
        env.step(td.set("action", torch.tensor([1])))
    genv = mdp.gym_env()
    genv.reset(seed=0)
    with pytest.raises(ValueError, match="masked"):
        genv.step(1)


@pytest.mark.parametrize(
    "action",
    [torch.tensor([2]), torch.tensor([-1]), torch.tensor([0.5]), torch.tensor([float("nan")])],
)
def test_invalid_actions_are_refused(action):
    env = MarsRover().torchrl_env(num_envs=1, seed=0)
    td = env.reset()
    with pytest.raises(ValueError, match="allowed"):
        env._step(td.set("action", action))


def test_every_finite_env_factory_is_registered():
    assert set(FINITE_ENVS) <= set(ENVS)
