"""The DQN pipeline's parts do what they claim: n-step targets stop at terminal states, the
paper's episode stacks hand over whole episodes, gradient clipping is applied, soft updates move
the target by tau, priorities follow the TD error, and DQN learns the Mars rover's Q-table."""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch
from tensordict import TensorDict
from torchrl.data.postprocs import MultiStep

from conftest import cli
from rlpipe.algos import dqn
from rlpipe.config import compose_run
from rlpipe.parts import losses, nets, replay
from rlpipe.parts.episodes import EpisodeStacks
from rlpipe.parts.update import UpdateStep
from rlpipe.run import worlds


def _trajectory(n_envs=2, steps=6, done_at=((1, 2),)):
    obs = torch.arange(steps).float().expand(n_envs, steps)[..., None].clone()
    done = torch.zeros(n_envs, steps, 1, dtype=torch.bool)
    for env, t in done_at:
        done[env, t] = True
    nxt = {
        "observation": obs + 1,
        "reward": torch.ones(n_envs, steps, 1),
        "done": done,
        "terminated": done.clone(),
        "truncated": torch.zeros_like(done),
    }
    return TensorDict(
        {"observation": obs, "next": TensorDict(nxt, [n_envs, steps])}, [n_envs, steps]
    )


def test_n_step_windows_that_reach_a_terminal_state_do_not_bootstrap():
    batch = _trajectory()
    ours = replay.NStepReturns(gamma=0.5, n_steps=3)(batch.clone())
    # env 1 terminates at t = 2: the windows starting at t = 0, 1, 2 all end there
    assert ours["next", "terminated"][1].squeeze(-1).tolist() == [
        True,
        True,
        True,
        False,
        False,
        False,
    ]
    assert ours["next", "reward"][1, 0].item() == pytest.approx(1 + 0.5 + 0.25)
    assert ours["steps_to_next_obs"][1].squeeze(-1).tolist() == [3, 2, 1, 3, 2, 1]
    # TorchRL's MultiStep alone leaves the early windows marked as non-terminal
    theirs = MultiStep(gamma=0.5, n_steps=3)(batch.clone())
    assert theirs["next", "terminated"][1, 0].item() is False


def test_episode_stacks_hand_over_whole_episodes_across_batches():
    stacks = EpisodeStacks()
    first = _trajectory(done_at=((1, 2),))
    done = stacks.push(first)
    assert [ep["observation"].squeeze(-1).tolist() for ep in done] == [[0, 1, 2]]
    second = _trajectory(done_at=((0, 1),))
    (episode,) = stacks.push(second)
    # env 0's episode began in the first batch (t = 0..5) and ended at t = 1 of the second
    assert episode["observation"].squeeze(-1).tolist() == [0, 1, 2, 3, 4, 5, 0, 1]


@pytest.fixture
def parts():
    cfg = compose_run(["experiment=mars_rover_dqn", "algo.batch_size=16"]).cfg
    env = worlds.make_env(cfg.env, seed=0)
    actor = nets.q_actor(cfg.algo, env)
    loss = losses.dqn_loss(cfg.algo, actor)
    data = env.rollout(40, break_when_any_done=False).reshape(-1)
    return cfg, actor, loss, data


def test_gradient_clipping_is_applied(parts):
    cfg, actor, loss, data = parts
    optim = losses.optimizer(cfg.algo, loss)
    params = list(loss.value_network_params.values(True, True))
    algo = dataclasses.replace(cfg.algo, max_grad_norm=1e-3)
    out = dqn.update(data[:16], losses.loss_value(loss), UpdateStep(params, optim, algo))
    clipped = torch.linalg.vector_norm(torch.stack([p.grad.norm() for p in params]))
    assert out["train/grad_norm"] > 1e-3  # the raw norm was larger ...
    assert clipped <= 1e-3 * (1 + 1e-4)  # ... and the step used the clipped gradient


def test_soft_update_moves_the_target_by_tau(parts):
    cfg, actor, loss, data = parts
    updater = losses.target_updater(cfg.algo, loss)
    online = [p.detach().clone() for p in loss.value_network_params.values(True, True)]
    target_before = [
        p.detach().clone() for p in loss.target_value_network_params.values(True, True)
    ]
    with torch.no_grad():
        for p in loss.value_network_params.values(True, True):
            p.add_(1.0)
    updater.step()
    tau = cfg.algo.tau
    for before, new_online, after in zip(
        target_before, online, loss.target_value_network_params.values(True, True)
    ):
        expected = (1 - tau) * before + tau * (new_online + 1.0)
        torch.testing.assert_close(after, expected)


def test_prioritized_replay_follows_the_td_error(parts):
    cfg, actor, loss, data = parts
    algo = compose_run(
        ["experiment=mars_rover_dqn", "algo.prioritized=true", "algo.batch_size=16"]
    ).cfg.algo
    replay_buffer = replay.replay_buffer(algo, 1000)
    replay_buffer.extend(data)
    sample = replay_buffer.sample()
    loss(sample)  # writes td_error
    replay_buffer.update_tensordict_priority(sample)
    sampler = replay_buffer.sampler
    index = sample["index"]
    expected = (sample["td_error"].reshape(-1).abs() + sampler._eps) ** algo.alpha
    got = torch.tensor([sampler._sum_tree[int(i)] for i in index])
    torch.testing.assert_close(got, expected.float(), rtol=1e-4, atol=1e-6)
    assert "priority_weight" in sample


def test_dqn_learns_the_mars_rover_q_table_within_5_percent(tmp_path):
    """On 12,000 of the preset's 20,000 frames: seeds 0-4 all end within 1% (the delivered
    policy is the best validation's, at 10,000 frames or the end)."""
    assert (
        cli(
            "train",
            "experiment=mars_rover_dqn",
            f"run_dir={tmp_path / 'run'}",
            "logger.wandb.mode=disabled",
            "collector.total_frames=12000",
        )
        == 0
    )
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["eval/policy_optimal"] == 1.0
    assert summary["eval/q_relative_error"] <= 0.05
    assert summary["eval/mean_return"] == pytest.approx(100.0)


# ---------------------------------------------------------------- the lecture lab's settings
LAB = "experiment=lunarlander_box2d_ng_lab"


@pytest.mark.parametrize("terminates", [False, True])
def test_the_time_limit_is_a_truncation_or_as_old_gym_a_termination(terminates):
    """env.time_limit_terminates: the step that hits the limit also terminates (no bootstrap
    past it, gym < 0.26's done); by default it only truncates. Earlier steps neither."""
    cfg = compose_run([LAB, "env.max_steps=5", f"env.time_limit_terminates={terminates}"]).cfg
    env = worlds.make_env(cfg.env, num_envs=1, seed=0)
    steps = env.rollout(5, break_when_any_done=False)["next"]
    assert steps["truncated"].squeeze(-1).tolist() == [False] * 4 + [True]
    assert steps["terminated"].squeeze(-1).tolist() == [False] * 4 + [terminates]
    assert bool(steps["done"][-1])


def test_keras_init_is_glorot_uniform_weights_and_zero_biases():
    cfg = compose_run([LAB, "algo.init=keras"]).cfg
    env = worlds.make_env(cfg.env, num_envs=1, seed=0)
    torch.manual_seed(0)
    layers = [m for m in nets.q_actor(cfg.algo, env).modules() if isinstance(m, torch.nn.Linear)]
    assert [tuple(m.weight.shape) for m in layers] == [(64, 8), (64, 64), (4, 64)]
    for m in layers:
        fan_out, fan_in = m.weight.shape
        bound = (6 / (fan_in + fan_out)) ** 0.5
        assert m.weight.abs().max() <= bound and m.weight.abs().max() > 0.9 * bound
        assert torch.all(m.bias == 0)
    torch.manual_seed(0)  # PyTorch's own: nonzero biases within 1/sqrt(fan_in)
    plain = [m for m in nets.q_actor(compose_run([LAB, "algo.init=torch"]).cfg.algo, env).modules()
             if isinstance(m, torch.nn.Linear)]  # fmt: skip
    assert all(m.bias.abs().max() > 0 for m in plain)


def test_adams_epsilon_is_the_configs():
    cfg = compose_run([LAB, "algo.adam_eps=1e-7"]).cfg
    env = worlds.make_env(cfg.env, num_envs=1, seed=0)
    loss = losses.dqn_loss(cfg.algo, nets.q_actor(cfg.algo, env))
    assert losses.optimizer(cfg.algo, loss).param_groups[0]["eps"] == 1e-7
