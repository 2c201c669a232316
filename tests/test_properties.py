"""Property-based tests (hypothesis) of the finite worlds and the lander: random action sequences
keep observations finite and within the specs, resets restore the start distribution, and lander
i of a batch behaves exactly like a single lander seeded as lander i."""

from __future__ import annotations

import numpy as np
import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rlpipe.envs import LanderEnv, MarsRover
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.registration import FINITE_WORLDS
from rlpipe.envs.seeding import member_seeds

WORLDS = {**FINITE_WORLDS, "MarsRoverMisstep": lambda: MarsRover(0.1)}
FEW = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(0, 2**31 - 1)
choices = st.lists(st.integers(0, 2**16), min_size=1, max_size=40)


@FEW
@given(name=st.sampled_from(sorted(WORLDS)), n=st.integers(1, 4), seed=seeds, picks=choices)
def test_finite_world_random_walks_stay_in_spec(name, n, seed, picks):
    world = WORLDS[name]()
    env = world.torchrl_env(n, seed=seed)
    support = np.flatnonzero(world.start > 0)
    td = env.reset()
    for pick in picks:
        # any action the mask allows, chosen by hypothesis
        allowed = [torch.nonzero(row).reshape(-1) for row in td["action_mask"]]
        td["action"] = torch.stack([a[pick % len(a)] for a in allowed])
        out, td = env.step_and_maybe_reset(td)
        nxt = out["next"]
        assert env.observation_spec.is_in(nxt.select(*env.observation_spec.keys()))
        assert torch.isfinite(nxt["reward"]).all()
        assert ((nxt["state"] >= 0) & (nxt["state"] < world.n_states)).all()
    # a reset after any walk starts every copy in the start distribution's support
    assert np.isin(env.reset()["state"].numpy(), support).all()


def test_finite_world_reset_restores_the_start_distribution():
    """4,000 grid worlds walked at random, then reset: the start states' frequencies are the
    model's start distribution (within 5 standard errors)."""
    world = FINITE_WORLDS["GridWorld"]()
    env = world.torchrl_env(4000, seed=0)
    td = env.reset()
    gen = torch.Generator().manual_seed(0)
    for _ in range(5):
        td["action"] = torch.randint(0, world.n_actions, (4000,), generator=gen)
        _, td = env.step_and_maybe_reset(td)
    counts = np.bincount(env.reset()["state"].numpy(), minlength=world.n_states)
    expected = world.start * 4000
    tolerance = 5 * np.sqrt(4000 * world.start * (1 - world.start)) + 1e-9
    assert (np.abs(counts - expected) <= tolerance).all()


def _actions(rng: np.random.Generator, env: LanderEnv, steps: int, extreme: bool):
    n = env.batch_size[0]
    if env.continuous:
        levels = [-1.0, 1.0] if extreme else [-1.0, -0.5, 0.0, 0.5, 1.0]
        return [
            torch.tensor(rng.choice(levels, size=(n, 2)), dtype=torch.float32) for _ in range(steps)
        ]
    return [torch.from_numpy(rng.integers(0, env.batch.task.num_actions, n)) for _ in range(steps)]


lander_cases = st.tuples(
    st.sampled_from(["land", "direct_landing", "stable_control"]), st.booleans(), st.booleans()
)


@settings(max_examples=12, deadline=None)
@given(case=lander_cases, n=st.integers(1, 3), seed=seeds, steps=st.integers(1, 80))
def test_lander_random_actions_stay_finite_and_in_bounds(case, n, seed, steps):
    task, continuous, extreme = case
    env = LanderEnv(n, task=task, continuous=continuous, seed=seed)
    bound = torch.from_numpy(env.batch.task.observation_bounds())
    td = env.reset()
    for action in _actions(np.random.default_rng(seed), env, steps, extreme):
        td["action"] = action
        out, td = env.step_and_maybe_reset(td)
        nxt = out["next"]
        assert env.observation_spec.is_in(nxt.select(*env.observation_spec.keys()))
        assert torch.isfinite(nxt["observation"]).all() and torch.isfinite(nxt["reward"]).all()
        assert (nxt["observation"].abs() <= bound).all(), nxt["observation"]
    # A reset after any history puts each lander in the start its generator draws: the whole
    # state row (positions, velocities, solver warm start, controls, applied forces) of a fresh
    # lander reset from the same generator state; nothing of the history is left over. (The
    # start is more than draw_start's state: the legs start on their stops, and land steps
    # Gymnasium's push before the first observation.)
    states = env.generator_states()
    observation = env.reset()["observation"]
    for i, state in enumerate(states):
        fresh = LanderBatch(1, task, continuous)
        fresh.set_generator_states([state])
        assert np.array_equal(fresh.reset()[0], observation[i].numpy())
        assert np.array_equal(fresh.physics.state[0], env.batch.physics.state[i])
        fresh.close()
    assert (env.batch.steps == 0).all() and (env.batch.fuel_used == 0).all()
    env.close()


@settings(max_examples=8, deadline=None)
@given(case=lander_cases, seed=seeds, steps=st.integers(1, 150))
def test_batched_lander_i_is_the_single_lander_seeded_with_its_stream(case, seed, steps):
    task, continuous, extreme = case
    n = 3
    batch = LanderEnv(n, task=task, continuous=continuous, seed=seed)
    streams = member_seeds(seed, n)
    singles = [LanderEnv(1, task=task, continuous=continuous, seed=[s]) for s in streams]
    actions = _actions(np.random.default_rng(seed), batch, steps, extreme)
    td = batch.reset()
    tds = [s.reset() for s in singles]
    for i in range(n):
        assert torch.equal(td["observation"][i], tds[i]["observation"][0])
    for action in actions:
        td["action"] = action
        out, td = batch.step_and_maybe_reset(td)
        for i, single in enumerate(singles):
            tds[i]["action"] = action[i : i + 1]
            one, tds[i] = single.step_and_maybe_reset(tds[i])
            for key in ("observation", "reward", "done", "terminated", "success"):
                assert torch.equal(out["next", key][i], one["next", key][0]), (i, key)
            assert torch.equal(td["observation"][i], tds[i]["observation"][0]), i  # after resets
    for env in [batch, *singles]:
        env.close()
