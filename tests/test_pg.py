"""The policy-gradient parts do what they claim: the reward-to-go and GAE advantages match
hand-computed examples and stop at episode ends, a REINFORCE step raises the probability of a
rewarded action, the entropy bonus raises the entropy, PPO takes its epochs of mini-batches, the
lecture's single-value input works, a relative goal needs REINFORCE on a finite world, a resumed
run continues, and REINFORCE learns the Cartoon Walker's gait."""

from __future__ import annotations

import csv
import json

import pytest
import torch
from tensordict import TensorDict
from torch import nn
from torchrl.modules import ValueOperator
from torchrl.objectives.value.functional import reward2go

from conftest import cli
from rlpipe.algos import actor_critic, reinforce
from rlpipe.config import compose_run
from rlpipe.parts import losses, nets
from rlpipe.parts.episodes import Window
from rlpipe.parts.update import UpdateStep
from rlpipe.run import worlds

GAMMA = 0.5
REWARDS = [1.0, 2.0, 3.0, 4.0, 5.0]
# two episodes in one time line: the first terminates at t = 2, the second is cut by the time
# limit at t = 4 (truncated)
TERMINATED = [False, False, True, False, False]
TRUNCATED = [False, False, False, False, True]


def _episodes(obs_dim: int = 3) -> TensorDict:
    n = len(REWARDS)
    terminated = torch.tensor(TERMINATED)[:, None]
    truncated = torch.tensor(TRUNCATED)[:, None]
    nxt = {
        "observation": torch.randn(n, obs_dim),
        "reward": torch.tensor(REWARDS)[:, None],
        "done": terminated | truncated,
        "terminated": terminated,
        "truncated": truncated,
    }
    return TensorDict(
        {
            "observation": torch.randn(n, obs_dim),
            "action": torch.zeros(n, dtype=torch.int64),
            "next": TensorDict(nxt, [n]),
        },
        [n],
    )


class Constant(nn.Module):
    """V(s) = c everywhere, so the bootstrapping is visible in the numbers."""

    def __init__(self, value: float):
        super().__init__()
        self.value = value

    def forward(self, observation):
        return torch.full((*observation.shape[:-1], 1), self.value)


def _walker(overrides=()):
    cfg = compose_run(["experiment=walker_reinforce", *overrides]).cfg
    return cfg, worlds.make_env(cfg.env, num_envs=1, seed=0)


def _estimate(loss, batch):
    with torch.no_grad():
        loss.value_estimator(batch)
    return batch["advantage"].squeeze(-1), batch["value_target"].squeeze(-1)


def test_reward_to_go_matches_the_hand_computed_one():
    cfg, env = _walker([f"algo.gamma={GAMMA}", "algo.normalize=false"])
    loss = losses.reinforce_loss(cfg.algo, nets.policy_actor(cfg.algo, env), _zero())
    advantage, target = _estimate(loss, _episodes())
    # G_t = r_t + gamma G_{t+1} within each episode, by hand at gamma = 0.5
    by_hand = torch.tensor([1 + 0.5 * (2 + 0.5 * 3), 2 + 0.5 * 3, 3, 4 + 0.5 * 5, 5])
    torch.testing.assert_close(advantage, by_hand)  # no baseline: A_t = G_t
    torch.testing.assert_close(target, by_hand)
    done = (torch.tensor(TERMINATED) | torch.tensor(TRUNCATED))[:, None]
    theirs = reward2go(torch.tensor(REWARDS)[:, None], done, GAMMA, time_dim=0)
    torch.testing.assert_close(advantage, theirs.squeeze(-1))


def _zero():
    return ValueOperator(nets.ZeroValue(), in_keys=["observation"])


def test_normalized_advantages_are_the_standardized_reward_to_go():
    cfg, env = _walker([f"algo.gamma={GAMMA}"])
    loss = losses.reinforce_loss(cfg.algo, nets.policy_actor(cfg.algo, env), _zero())
    advantage, target = _estimate(loss, _episodes())
    assert advantage.mean().abs() < 1e-6 and advantage.std() == pytest.approx(1.0)
    torch.testing.assert_close(advantage, (target - target.mean()) / target.std())


def test_baseline_bootstraps_at_the_time_limit_but_not_at_a_terminal_state():
    cfg, env = _walker([f"algo.gamma={GAMMA}", "algo.normalize=false", "algo.baseline=true"])
    c = 10.0
    critic = ValueOperator(Constant(c), in_keys=["observation"])
    loss = losses.reinforce_loss(cfg.algo, nets.policy_actor(cfg.algo, env), critic)
    advantage, target = _estimate(loss, _episodes())
    g4 = 5 + GAMMA * c  # truncated: the episode would go on, V(s_5) stands in for the rest
    expected = torch.tensor([1 + GAMMA * (2 + GAMMA * 3), 2 + GAMMA * 3, 3, 4 + GAMMA * g4, g4])
    torch.testing.assert_close(target, expected)
    torch.testing.assert_close(advantage, expected - c)


def test_gae_advantages_stop_at_episode_ends():
    cfg = compose_run(["experiment=lander_ppo", f"algo.gamma={GAMMA}", "algo.gae_lambda=0.5"]).cfg
    env = worlds.make_env(cfg.env, num_envs=1, seed=0)
    c = 2.0
    critic = ValueOperator(Constant(c), in_keys=["observation"])
    loss = losses.actor_critic_loss(cfg.algo, nets.policy_actor(cfg.algo, env), critic)
    advantage, _ = _estimate(loss, _episodes(obs_dim=8))
    lam = 0.5
    delta = [r + GAMMA * c * (not terminal) - c for r, terminal in zip(REWARDS, TERMINATED)]
    a2 = delta[2]
    a1 = delta[1] + GAMMA * lam * a2
    a0 = delta[0] + GAMMA * lam * a1
    a4 = delta[4]  # truncated: bootstraps from V, and the recursion stops there
    a3 = delta[3] + GAMMA * lam * a4
    torch.testing.assert_close(advantage, torch.tensor([a0, a1, a2, a3, a4]))


def _one_state_batch(actions: list[int], rewards: list[float]) -> TensorDict:
    """Every step its own one-step episode in state 0: the reward-to-go is the reward."""
    n = len(actions)
    obs = torch.nn.functional.one_hot(torch.zeros(n, dtype=torch.int64), 16).float()
    done = torch.ones(n, 1, dtype=torch.bool)
    nxt = {
        "observation": obs.clone(),
        "reward": torch.tensor(rewards)[:, None],
        "done": done,
        "terminated": done.clone(),
        "truncated": torch.zeros_like(done),
    }
    return TensorDict(
        {"observation": obs, "action": torch.tensor(actions), "next": TensorDict(nxt, [n])}, [n]
    )


def _probabilities(actor) -> torch.Tensor:
    obs = torch.nn.functional.one_hot(torch.zeros(1, dtype=torch.int64), 16).float()
    with torch.no_grad():
        return actor.get_dist(TensorDict({"observation": obs}, [1])).probs[0]


def _step(overrides, batch):
    cfg, env = _walker(overrides)
    actor = nets.policy_actor(cfg.algo, env)
    loss = losses.reinforce_loss(cfg.algo, actor, nets.zero_value(env))
    params = list(loss.parameters())
    optim = torch.optim.SGD(params, lr=0.5)
    before = _probabilities(actor)
    metrics = reinforce.update(batch, loss, UpdateStep(params, optim, cfg.algo), cfg.algo)
    return before, _probabilities(actor), metrics


def test_a_reinforce_step_raises_the_probability_of_the_rewarded_action():
    batch = _one_state_batch([0, 1, 2, 3] * 4, [0.0, 0.0, 1.0, 0.0] * 4)
    before, after, _ = _step(["algo.entropy_coeff=0"], batch)
    assert after[2] > before[2]
    assert all(after[a] < before[a] for a in (0, 1, 3))


def test_the_entropy_bonus_raises_the_entropy():
    batch = _one_state_batch([0] * 8, [1.0] * 8)  # equal returns: standardized advantages 0
    before, after, metrics = _step(["algo.entropy_coeff=1.0"], batch)

    def entropy(p):
        return -(p * p.log()).sum()

    assert entropy(after) > entropy(before)
    assert metrics["train/entropy"] == pytest.approx(entropy(before).item(), rel=1e-5)


def test_the_entropy_bonus_falls_linearly_to_its_end_over_the_run(tmp_path):
    """algo.entropy_coeff_end: each update weighs the entropy as the frames say, logged as
    train/entropy_coeff and paid in loss/entropy (= -coeff * entropy)."""
    folder = tmp_path / "run"
    run = ["collector.total_frames=4000", "eval.stop_at_goal=false", "logger.every_frames=1000",
           "algo.entropy_coeff=0.4", "algo.entropy_coeff_end=0.0"]  # fmt: skip
    assert cli("train", "experiment=walker_reinforce", f"run_dir={folder}",
               "logger.wandb.mode=disabled", *run) == 0  # fmt: skip
    with open(folder / "metrics.csv") as handle:
        rows = [r for r in csv.DictReader(handle) if r.get("train/entropy_coeff")]
    # 10 walkers, 1000 frames a batch, one update per batch: the update after f frames
    assert [float(r["train/entropy_coeff"]) for r in rows] == pytest.approx(
        [0.4 * (1 - f / 4000) for f in (1000, 2000, 3000, 4000)]
    )
    for r in rows:
        paid = -float(r["train/entropy_coeff"]) * float(r["train/entropy"])
        assert float(r.get("loss/entropy") or 0.0) == pytest.approx(paid, abs=1e-6)


def test_ppo_takes_epochs_of_minibatches():
    cfg = compose_run(["experiment=lander_ppo", "algo.epochs=3", "algo.minibatch_size=32"]).cfg
    env = worlds.make_env(cfg.env, num_envs=4, seed=0)
    actor = nets.policy_actor(cfg.algo, env)
    loss = losses.actor_critic_loss(cfg.algo, actor, nets.value_network(cfg.algo, env))
    params = list(loss.parameters())
    with torch.no_grad():
        batch = env.rollout(25, actor, break_when_any_done=False)  # [4, 25]: 100 frames
    window = Window()
    minibatches = actor_critic.minibatch_buffer(cfg.algo, batch.numel())
    before = [p.detach().clone() for p in params]
    step = UpdateStep(params, torch.optim.Adam(params), cfg.algo)
    steps = actor_critic.update(batch, loss, step, cfg.algo, minibatches, window)
    assert steps == 3 * (100 // 32)
    assert len(window.values["loss/policy"]) == steps
    assert any(not torch.equal(b, p) for b, p in zip(before, params))


def test_the_single_value_input_is_the_state_index():
    cfg, env = _walker(["env.observation=index"])
    actor = nets.policy_actor(cfg.algo, env)
    td = actor(env.reset())
    assert td["logits"].shape == (1, 4)
    assert nets.StateIndex(16)(torch.tensor([0, 15])).squeeze(-1).tolist() == [0.0, 15.0]


@pytest.mark.parametrize("experiment", ["cartpole_reinforce", "mars_rover_dqn"])
def test_a_relative_goal_needs_reinforce_on_a_finite_world(experiment, tmp_path, capsys):
    folder = tmp_path / "run"
    code = cli("train", f"experiment={experiment}", "eval.goal_fraction=0.9", f"run_dir={folder}")
    assert code == 2
    err = capsys.readouterr().err
    assert "eval.goal_fraction=0.9" in err and len(err.strip().splitlines()) == 1
    assert not folder.exists()


def test_reinforce_learns_the_walkers_gait(tmp_path):
    folder = tmp_path / "run"
    assert cli("train", "experiment=walker_reinforce", f"run_dir={folder}",
               "logger.wandb.mode=disabled") == 0  # fmt: skip
    summary = json.loads((folder / "summary.json").read_text())
    reference = summary[reinforce.REFERENCE_KEY]
    assert reference > 0
    assert summary["eval/mean_return"] >= 0.95 * reference
    assert summary["goal/frames"] <= summary["train/frames"]


def test_a_resumed_reinforce_run_continues_its_counters(tmp_path):
    folder = tmp_path / "run"
    first = [
        "collector.total_frames=3000",
        "checkpoint.every_frames=1000",
        "eval.stop_at_goal=false",
    ]
    assert cli("train", "experiment=walker_reinforce", f"run_dir={folder}",
               "logger.wandb.mode=disabled", *first) == 0  # fmt: skip
    assert cli("train", f"resume={folder}", "collector.total_frames=5000") == 0
    summary = json.loads((folder / "summary.json").read_text())
    # 10 walkers, 1000 frames a batch: 10 whole episodes and one update per batch
    assert summary["train/frames"] == 5000
    assert summary["train/updates"] == 5 and summary["train/episodes"] == 50
