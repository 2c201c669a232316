"""The gradient step every family shares (parts.update.UpdateStep) and the learning-rate schedule
(torch's LambdaLR over a run's batches): the non-finite policy of each family, its metric names,
and the schedule's values, resumed from a checkpoint's state."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from rlpipe.algos import actor_critic, dqn, reinforce
from rlpipe.config import compose_run
from rlpipe.parts import losses, nets
from rlpipe.parts.update import UpdateStep, linear_lr, step_schedule
from rlpipe.run import worlds
from rlpipe.run.bookkeeping import NonFiniteError


def _dqn(overrides):
    cfg = compose_run(["experiment=mars_rover_dqn", *overrides]).cfg
    env = worlds.make_env(cfg.env, seed=0)
    actor = nets.q_actor(cfg.algo, env)
    loss = losses.dqn_loss(cfg.algo, actor)
    optim = losses.optimizer(cfg.algo, loss)
    step = UpdateStep(loss.value_network_params.values(True, True), optim, cfg.algo)
    batch = env.rollout(16, break_when_any_done=False).reshape(-1)
    return loss, step, batch, lambda b: dqn.update(b, losses.loss_value(loss), step)


def _ppo(overrides):
    cfg = compose_run(["experiment=lander_ppo", *overrides]).cfg
    env = worlds.make_env(cfg.env, num_envs=2, seed=0)
    actor = nets.policy_actor(cfg.algo, env)
    loss = losses.actor_critic_loss(cfg.algo, actor, nets.value_network(cfg.algo, env))
    params = list(loss.parameters())
    step = UpdateStep(params, torch.optim.Adam(params), cfg.algo)
    with torch.no_grad():
        batch = env.rollout(8, actor, break_when_any_done=False)
        loss.value_estimator(batch)
    return loss, step, batch.reshape(-1), lambda b: actor_critic.step(b, loss, step)


def _reinforce(overrides):
    cfg = compose_run(["experiment=walker_reinforce", "algo.baseline=true", *overrides]).cfg
    env = worlds.make_env(cfg.env, seed=0)
    actor = nets.policy_actor(cfg.algo, env)
    loss = losses.reinforce_loss(cfg.algo, actor, nets.value_network(cfg.algo, env))
    params = list(loss.parameters())
    step = UpdateStep(params, torch.optim.Adam(params), cfg.algo)
    with torch.no_grad():
        batch = env.rollout(12, actor, break_when_any_done=False).reshape(-1)
    batch["next", "done"][-1] = True  # one whole episode
    return loss, step, batch, lambda b: reinforce.update(b, loss, step, cfg.algo)


FAMILIES = {
    "dqn": (_dqn, "loss/td"),
    "ppo": (_ppo, "loss/total"),
    "reinforce": (_reinforce, "loss/total"),
}


def _poisoned(batch):
    """The batch with NaN rewards (and the advantages computed from them): every family's loss
    turns NaN."""
    bad = batch.clone()
    for key in (("next", "reward"), "advantage", "value_target"):
        if key in bad.keys(True):
            bad[key] = torch.full_like(bad[key], float("nan"))
    return bad


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_logs_the_same_names_and_steps(family):
    make, total_name = FAMILIES[family]
    loss, _, batch, update = make([])
    before = [p.detach().clone() for p in loss.parameters()]
    out = update(batch)
    assert {"train/grad_norm", "train/skipped_batches"} <= set(out)
    assert total_name in out and out["train/skipped_batches"] == 0
    assert all(torch.isfinite(v).all() for v in out.values())
    assert any(not torch.equal(b, p) for b, p in zip(before, loss.parameters()))


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_skips_a_nonfinite_batch_when_asked(family):
    make, _ = FAMILIES[family]
    loss, _, batch, update = make(["algo.on_nonfinite=skip"])
    before = [p.detach().clone() for p in loss.parameters()]
    out = update(_poisoned(batch))
    assert out == {"train/skipped_batches": torch.tensor(1.0)}
    assert all(torch.equal(b, p) for b, p in zip(before, loss.parameters()))
    assert all(p.grad is None for p in loss.parameters())
    assert update(batch)["train/skipped_batches"] == 0  # the next good batch trains


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_stops_on_a_nonfinite_batch_by_default(family):
    make, total_name = FAMILIES[family]
    loss, _, batch, update = make([])
    before = [p.detach().clone() for p in loss.parameters()]
    with pytest.raises(NonFiniteError, match=f"{total_name} is nan.*on_nonfinite=skip"):
        update(_poisoned(batch))
    assert all(torch.equal(b, p) for b, p in zip(before, loss.parameters()))


def test_the_gradient_is_clipped_before_the_step():
    layer = torch.nn.Linear(3, 1)
    algo = compose_run(["experiment=lander_ppo", "algo.max_grad_norm=0.01"]).cfg.algo
    step = UpdateStep(layer.parameters(), torch.optim.SGD(layer.parameters(), lr=1.0), algo)
    x = torch.full((4, 3), 100.0)
    before = [p.detach().clone() for p in layer.parameters()]
    out = step(layer(x).pow(2).mean(), {"loss/value": layer(x).pow(2).mean()})
    assert out["train/grad_norm"] > 0.01  # the raw norm
    with torch.no_grad():
        deltas = [(p - b).flatten() for p, b in zip(layer.parameters(), before)]
    moved = torch.linalg.vector_norm(torch.cat(deltas)).item()
    assert moved == pytest.approx(0.01, rel=1e-4)  # SGD at lr 1 moved by the clipped gradient


def _schedule(lr_end, total=1000, per_batch=100):
    cfg = compose_run(
        [
            "experiment=lander_pqn",
            f"collector.total_frames={total}",
            f"collector.frames_per_batch={per_batch}",
        ]
    ).cfg
    optim = torch.optim.SGD(torch.nn.Linear(1, 1).parameters(), lr=0.5)
    return optim, linear_lr(optim, 0.5, lr_end, cfg)


def test_the_schedule_falls_linearly_over_the_frames_and_resumes():
    optim, schedule = _schedule(lr_end=0.1)
    rates = [optim.param_groups[0]["lr"]]
    for _ in range(12):  # two batches past the total: the rate stays at lr_end
        rates.append(step_schedule(schedule))
    expected = [0.5 + min(b / 10, 1.0) * (0.1 - 0.5) for b in range(13)]
    assert rates == pytest.approx(expected)
    assert [g["lr"] for g in optim.param_groups] == pytest.approx([0.1])
    # a resumed run: the optimizer's saved rate, then the schedule's saved batches
    saved_optim, saved = _schedule(lr_end=0.1)
    for _ in range(4):
        step_schedule(saved)
    optim2, resumed = _schedule(lr_end=0.1)
    optim2.load_state_dict(saved_optim.state_dict())
    resumed.load_state_dict(saved.state_dict())
    assert step_schedule(resumed) == pytest.approx(expected[5])


def test_a_constant_rate_and_the_annealing_to_zero():
    optim, constant = _schedule(lr_end=None)
    assert [step_schedule(constant) for _ in range(11)] == pytest.approx([0.5] * 11)
    optim, annealed = _schedule(lr_end=0.0)
    rates = [optim.param_groups[0]["lr"], *(step_schedule(annealed) for _ in range(9))]
    # CleanRL's PPO: the first batch at lr, the last (the 10th) at lr / 10, never 0
    assert rates == pytest.approx([0.5 * (1 - b / 10) for b in range(10)])
    assert rates[-1] > 0
    assert isinstance(annealed, torch.optim.lr_scheduler.LRScheduler)


def test_the_window_logs_the_spread_of_the_actions_and_the_q_values():
    """What a diagnosis of a collapsed policy or a runaway bootstrap reads in metrics.csv."""
    from rlpipe.parts.episodes import Window

    window = Window()
    for actions in ([0, 0, 0, 1], [0, 0, 2, 0]):  # 6 of 8 actions are 0
        batch = TensorDict(
            {
                "action": torch.tensor(actions),
                "action_value": torch.tensor([[1.0, 3.0, 0.0]] * 4),
                "next": {
                    "done": torch.zeros(4, 1, dtype=torch.bool),
                    "episode_reward": torch.zeros(4, 1),
                },
            },
            [4],
        )
        window.add_episodes(batch)
    out = window.flush()
    share = torch.tensor([6, 1, 1], dtype=torch.float64) / 8
    assert out["train/action_top_share"] == pytest.approx(0.75)
    assert out["train/action_entropy"] == pytest.approx(float(-(share * share.log()).sum()))
    assert out["train/q_max"] == pytest.approx(3.0)
    assert "train/action_entropy" not in window.flush()  # counted afresh after each row
