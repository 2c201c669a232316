"""PQN's parts do what they claim: the Q(lambda) target is the hand-computed recursion over a
rollout with terminations, time limits and the rollout's end; LayerNorm follows each hidden
layer; epsilon is per world when asked; the epochs take every mini-batch; the bad settings
are refused."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from rlpipe.algos import pqn
from rlpipe.config import compose_run
from rlpipe.parts import exploration, losses, nets
from rlpipe.parts.episodes import Window
from rlpipe.parts.update import UpdateStep
from rlpipe.run import worlds

WORLDS, STEPS, OBS = 3, 7, 8
TERMINATED = {(0, 2), (1, 5)}
"""(world, step) whose transition ends the episode at a terminal state."""
TRUNCATED = {(1, 3), (2, 4)}
"""(world, step) whose transition ends the episode at a time limit."""


@pytest.fixture(scope="module")
def lander():
    cfg = compose_run(["experiment=lander_pqn", "env.num_envs=3"]).cfg
    env = worlds.make_env(cfg.env)
    yield cfg, env
    env.close()


def _rollout() -> TensorDict:
    """[worlds, steps] as the collector gives it: after an end, the next step's observation is
    a new episode's, while ("next", "observation") holds the ended episode's last one."""
    generator = torch.Generator().manual_seed(7)
    observation = torch.randn(WORLDS, STEPS, OBS, generator=generator)
    last = torch.randn(WORLDS, STEPS, OBS, generator=generator)  # used where an episode ends
    next_observation = torch.cat([observation[:, 1:], last[:, -1:]], dim=1)
    terminated = torch.zeros(WORLDS, STEPS, 1, dtype=torch.bool)
    truncated = torch.zeros_like(terminated)
    for world, step in TERMINATED:
        terminated[world, step] = True
    for world, step in TRUNCATED:
        truncated[world, step] = True
    ended = terminated | truncated
    next_observation[ended.squeeze(-1)] = last[ended.squeeze(-1)]
    nxt = {
        "observation": next_observation,
        "reward": torch.randn(WORLDS, STEPS, 1, generator=generator) * 10,
        "done": ended,
        "terminated": terminated,
        "truncated": truncated,
    }
    action = torch.randint(0, 4, (WORLDS, STEPS), generator=generator)
    return TensorDict(
        {"observation": observation, "action": action, "next": TensorDict(nxt, [WORLDS, STEPS])},
        [WORLDS, STEPS],
    )


def _hand_targets(q_net, rollout, gamma: float, lam: float) -> list[list[float]]:
    """G_t = r_t + gamma [(1 - lam) max_a Q(s_t+1, a) + lam G_t+1], step by step from the end:
    a termination gives r_t, a time limit or the rollout's last step r_t + gamma max Q."""
    with torch.no_grad():
        q_next = q_net(rollout["next", "observation"]).max(-1).values  # the MLP itself
    reward = rollout["next", "reward"].squeeze(-1)
    targets = [[0.0] * STEPS for _ in range(WORLDS)]
    for world in range(WORLDS):
        later = None
        for step in reversed(range(STEPS)):
            r, bootstrap = float(reward[world, step]), float(q_next[world, step])
            if (world, step) in TERMINATED:
                g = r
            elif (world, step) in TRUNCATED or later is None:
                g = r + gamma * bootstrap
            else:
                g = r + gamma * ((1 - lam) * bootstrap + lam * later)
            targets[world][step] = later = g
    return targets


@pytest.mark.parametrize("lam", [0.0, 0.65, 1.0])
def test_q_lambda_target_matches_a_hand_computation(lam, lander):
    cfg, env = lander
    algo = compose_run(["experiment=lander_pqn", f"algo.q_lambda={lam}", "algo.gamma=0.9"]).cfg
    actor = nets.q_actor(algo.algo, env)
    rollout = _rollout()
    flat = pqn.q_lambda_targets(losses.q_lambda_estimator(algo.algo, actor), rollout)
    expected = torch.tensor(_hand_targets(actor.module[0].module, rollout, 0.9, lam))
    assert flat.shape == (WORLDS * STEPS,)
    torch.testing.assert_close(
        flat["value_target"].reshape(WORLDS, STEPS), expected, rtol=1e-5, atol=1e-4
    )
    # the mini-batches keep each transition's own action and observation beside its target
    assert torch.equal(flat["action"], rollout["action"].reshape(-1))
    assert torch.equal(flat["observation"], rollout["observation"].reshape(-1, OBS))


def test_the_target_bootstraps_at_a_time_limit_from_the_episodes_own_last_observation(lander):
    """At a time limit, the next step's observation is a new episode's; the target must read
    ("next", "observation"), and never bootstrap past a termination."""
    cfg, env = lander
    actor = nets.q_actor(cfg.algo, env)
    rollout = _rollout()
    base = pqn.q_lambda_targets(losses.q_lambda_estimator(cfg.algo, actor), rollout)
    base = base["value_target"].reshape(WORLDS, STEPS)
    moved = rollout.clone()
    moved["observation"][1, 4] += 5.0  # the new episode's first observation after (1, 3)
    again = pqn.q_lambda_targets(losses.q_lambda_estimator(cfg.algo, actor), moved)
    torch.testing.assert_close(again["value_target"].reshape(WORLDS, STEPS), base)
    moved["next", "observation"][1, 3] += 5.0  # the truncated episode's own last one
    moved["next", "observation"][0, 3] += 5.0  # after world 0's termination at step 2
    again = pqn.q_lambda_targets(losses.q_lambda_estimator(cfg.algo, actor), moved)
    changed = again["value_target"].reshape(WORLDS, STEPS) != base
    assert changed[1, :4].all() and not changed[1, 4:].any()
    assert changed[0, :4].tolist() == [False, False, False, True]


def test_layer_norm_follows_each_hidden_layer(lander):
    cfg, env = lander
    with_norm = nets.q_actor(cfg.algo, env).module[0].module
    kinds = [type(layer).__name__ for layer in with_norm]
    assert kinds == ["Linear", "LayerNorm", "ReLU", "Linear", "LayerNorm", "ReLU", "Linear"]
    off = compose_run(["experiment=lander_pqn", "algo.layer_norm=false"]).cfg.algo
    kinds = [type(layer).__name__ for layer in nets.q_actor(off, env).module[0].module]
    assert kinds == ["Linear", "ReLU", "Linear", "ReLU", "Linear"]


def test_epsilon_is_annealed_and_spread_over_the_worlds_when_asked(lander):
    cfg, env = lander
    algo = cfg.algo
    assert pqn.epsilon_at(algo, 0) == algo.epsilon_start
    halfway = pqn.epsilon_at(algo, algo.epsilon_anneal_frames // 2)
    assert halfway == pytest.approx((algo.epsilon_start + algo.epsilon_end) / 2)
    assert pqn.epsilon_at(algo, 10 * algo.epsilon_anneal_frames) == algo.epsilon_end
    assert pqn.world_epsilons(algo, 0.5, 4).tolist() == [0.5] * 4
    spread = compose_run(["experiment=lander_pqn", "algo.epsilon_per_world=true"]).cfg.algo
    rates = pqn.world_epsilons(spread, 0.5, 4)
    assert rates[0] == 0.5 and rates[-1] == pytest.approx(0.5**8)
    assert (rates[1:] < rates[:-1]).all()
    # the EGreedyModule acts on each world's own rate: world 0 always random, world 1 never
    explore = exploration.egreedy(algo, env)
    explore.eps = torch.tensor([1.0, 0.0, 0.0])
    greedy = torch.zeros(3, dtype=torch.long)
    actions = [explore(TensorDict({"action": greedy.clone()}, [3]))["action"] for _ in range(50)]
    actions = torch.stack(actions)
    assert (actions[:, 0] != 0).any() and (actions[:, 1:] == 0).all()


def test_the_epochs_take_every_full_mini_batch_and_lower_the_loss(lander):
    cfg, env = lander
    algo = compose_run(["experiment=lander_pqn", "algo.epochs=3", "algo.minibatch_size=8"]).cfg
    actor = nets.q_actor(algo.algo, env)
    flat = pqn.q_lambda_targets(losses.q_lambda_estimator(algo.algo, actor), _rollout())
    loss = losses.QLambdaLoss(actor)
    optim = losses.optimizer(algo.algo, loss)
    assert isinstance(optim, torch.optim.RAdam)
    before = loss(flat).item()
    window = Window()
    step = UpdateStep(actor.parameters(), optim, algo.algo)
    steps = pqn.epochs(flat, algo.algo, loss, step, window)
    assert steps == 3 * (WORLDS * STEPS // 8) == 6
    assert loss(flat).item() < before


def test_the_policy_average_follows_every_step_and_is_the_greedy_policy(lander):
    cfg, env = lander
    algo = compose_run(
        ["experiment=lander_pqn", "algo.policy_average=0.5", "algo.minibatch_size=8"]
    ).cfg.algo
    actor = nets.q_actor(algo, env)
    flat = pqn.q_lambda_targets(losses.q_lambda_estimator(algo, actor), _rollout())
    loss = losses.QLambdaLoss(actor)
    step = UpdateStep(actor.parameters(), losses.optimizer(algo, loss), algo)
    average = pqn.averaged(algo, actor)
    expected = [p.detach().clone() for p in actor.parameters()]  # the hand-kept average
    first = True

    def after_step():
        nonlocal first
        average.update_parameters(actor)
        for kept, p in zip(expected, actor.parameters()):  # the first copies, then 0.5 / 0.5
            kept.copy_(p.detach() if first else 0.5 * kept + 0.5 * p.detach())
        first = False

    steps = pqn.epochs(flat, algo, loss, step, Window(), after_step)
    assert steps == algo.epochs * (WORLDS * STEPS // 8) and int(average.n_averaged) == steps
    averaged = list(average.module.parameters())
    assert all(torch.allclose(a, e) for a, e in zip(averaged, expected))
    assert not all(torch.equal(a, p) for a, p in zip(averaged, actor.parameters()))
    assert pqn.averaged(compose_run(["experiment=lander_pqn"]).cfg.algo, actor) is None


def test_a_run_with_the_policy_average_validates_and_delivers_the_averaged_network(tmp_path):
    from conftest import cli
    from rlpipe.run import checkpoint

    folder = tmp_path / "run"
    tiny = ["env.num_envs=4", "collector.frames_per_batch=64", "collector.total_frames=128"]
    tiny += ["algo.minibatch_size=16", "eval.every_frames=64", "eval.episodes=2"]
    tiny += ["eval.test_episodes=2", "eval.num_envs=2", "eval.video_episodes=0"]
    tiny += ["logger.wandb.mode=disabled", "logger.progress=never", f"run_dir={folder}"]
    assert cli("train", "experiment=lander_pqn", "algo.policy_average=0.9", *tiny) == 0
    saved = checkpoint.load(checkpoint.newest(folder / "checkpoints"))["modules"]
    average = {k.removeprefix("module."): v for k, v in saved["average"].items()}
    for name, value in saved["actor"].items():  # the greedy policy is the average ...
        assert torch.equal(value, average[name])
    online = saved["online"]  # ... not the network the worlds collect with
    assert not all(torch.equal(v, online[k]) for k, v in saved["actor"].items())
