"""Results that hold: independent seed streams, a resumed run continuing its episode stream,
validation / confirmation / test episodes, goals counted only when confirmed, the best and the
delivered checkpoint, n-step episode counts, and priorities that are |TD error|."""

from __future__ import annotations

import csv
import itertools
import json

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from conftest import cli
from rlpipe.config import compose_run
from rlpipe.parts import losses, nets, replay
from rlpipe.run import checkpoint, worlds
from rlpipe.run.seeding import stream

LANDER = compose_run(["experiment=lander_dqn"]).cfg
PURPOSES = [("train", 0), ("train", 1), ("validation",), ("confirm", 0), ("test",)]


def _starts(seed: int, key: tuple) -> torch.Tensor:
    env = worlds.make_env(LANDER.env, num_envs=16, seed=stream(seed, *key))
    return env.reset()["observation"]


def test_seeds_and_purposes_share_no_world():
    """Every (seed, purpose) stream starts its 16 landers differently from every other: with
    seed + i per lander, seeds 0 and 1 shared 15 of 16 training worlds."""
    starts = {(seed, key): _starts(seed, key) for seed in (0, 1) for key in PURPOSES}
    for (a, first), (b, second) in itertools.combinations(starts.items(), 2):
        same = (first[:, None, :] == second[None, :, :]).all(-1)
        assert not same.any(), (a, b)
    again = _starts(0, ("train", 0))
    assert torch.equal(again, starts[(0, ("train", 0))])  # the same seed: the same worlds


def test_restored_training_worlds_continue_their_stream():
    cfg = compose_run(["experiment=lander_dqn", "env.num_envs=4", "+env.options.max_steps=20"]).cfg
    env = worlds.training_env(cfg)
    env.rollout(60, break_when_any_done=False)  # three episodes per lander
    saved = worlds.Generators(env).state_dict()
    following = env.reset()["observation"]
    fresh = worlds.training_env(cfg)
    first = fresh.reset()["observation"]
    resumed = worlds.training_env(cfg)
    worlds.Generators(resumed).load_state_dict(saved)
    assert torch.equal(resumed.reset()["observation"], following)
    assert not torch.equal(following, first), "a resumed run must not replay the first episodes"


def test_gymnasium_worlds_are_seeded_per_copy_and_restored():
    cfg = compose_run(["experiment=lunarlander_box2d_dqn", "env.num_envs=3"]).cfg
    env = worlds.make_env(cfg.env, seed=stream(0, "train", 0))
    starts = env.reset()["observation"]
    assert not torch.equal(starts[0], starts[1])  # not s, s + 1, s + 2 of one stream
    states = worlds.generator_states(env)
    env.rollout(50, break_when_any_done=False)
    worlds.set_generator_states(env, states)
    assert len(states) == 3


def test_n_step_returns_count_each_episode_once(tmp_path):
    """A random-policy run counts the same episodes on the same frames with n = 1 and n = 3
    (n-step windows repeat an episode's end up to n times)."""
    counts = {}
    for n in (1, 3):
        folder = tmp_path / f"n{n}"
        args = [
            "train",
            "experiment=lander_dqn",
            f"run_dir={folder}",
            f"algo.n_step={n}",
            "collector.total_frames=4096",
            "collector.init_random_frames=4096",  # uniformly random actions throughout
            "algo.compile=false",
            "eval.every_frames=100000",
            "eval.episodes=2",
            "eval.num_envs=2",
            "eval.test_episodes=2",
            "eval.video_episodes=0",
            "logger.wandb.mode=disabled",
        ]
        assert cli(*args) == 0
        summary = json.loads((folder / "summary.json").read_text())
        counts[n] = summary["train/episodes"]
    assert counts[1] == counts[3] > 10


def test_n_step_on_whole_episodes_of_the_episode_stacks():
    episode = TensorDict(
        {
            "observation": torch.arange(5.0).unsqueeze(-1),
            "next": {
                "observation": torch.arange(1.0, 6.0).unsqueeze(-1),
                "reward": torch.ones(5, 1),
                "done": torch.tensor([[False]] * 4 + [[True]]),
                "terminated": torch.tensor([[False]] * 4 + [[True]]),
                "truncated": torch.zeros(5, 1, dtype=torch.bool),
            },
        },
        [5],
    )
    out = replay.NStepReturns(gamma=0.5, n_steps=3)(episode.unsqueeze(0)).squeeze(0)
    # r_t + 0.5 r_{t+1} + 0.25 r_{t+2}, cut at the episode's end
    assert out["next", "reward"].reshape(-1).tolist() == [1.75, 1.75, 1.75, 1.5, 1.0]
    assert out["next", "terminated"].reshape(-1).tolist() == [False, False, True, True, True]


@pytest.fixture
def prioritized():
    cfg = compose_run(
        ["experiment=mars_rover_dqn", "algo.prioritized=true", "algo.batch_size=64", "algo.loss=l2"]
    ).cfg
    env = worlds.make_env(cfg.env, num_envs=4, seed=stream(0, "train", 0))
    data = env.rollout(64, break_when_any_done=False).reshape(-1)
    actor = nets.q_actor(cfg.algo, env)
    return cfg, actor, losses.dqn_loss(cfg.algo, actor), data


def test_priority_is_the_absolute_td_error(prioritized):
    cfg, actor, loss, data = prioritized
    buffer = replay.replay_buffer(cfg.algo, 1000)
    buffer.extend(data)
    sample = buffer.sample()
    sample.set("priority_weight", torch.ones(sample.shape[0]))
    value = loss(sample)["loss"]  # L2: the mean of the squared TD errors it writes
    squared = sample["td_error"].reshape(-1)
    torch.testing.assert_close(value, squared.mean())
    replay.update_priorities(buffer, sample)
    sampler = buffer.sampler
    leaves = torch.tensor([sampler._sum_tree[int(i)] for i in sample["index"]])
    expected = (squared.sqrt() + sampler._eps) ** cfg.algo.alpha  # (|delta| + eps)^alpha
    torch.testing.assert_close(leaves, expected.float(), rtol=1e-4, atol=1e-6)


def test_sampling_frequencies_follow_the_priorities(prioritized):
    cfg, _, _, data = prioritized
    buffer = replay.replay_buffer(cfg.algo, 1000)
    buffer.extend(data[:4])
    deltas = torch.tensor([0.1, 1.0, 2.0, 4.0])
    buffer.update_priority(torch.arange(4), deltas)
    counts = torch.zeros(4)
    torch.manual_seed(0)
    for _ in range(300):
        counts += torch.bincount(buffer.sample()["index"], minlength=4)
    expected = (deltas + buffer.sampler._eps) ** cfg.algo.alpha
    expected = expected / expected.sum() * counts.sum()
    spread = expected.sqrt() * 4  # four standard deviations of a Poisson count
    assert ((counts - expected).abs() < spread).all(), (counts, expected)


def test_the_loss_applies_the_importance_weights(prioritized):
    _, actor, loss, data = prioritized
    batch = data[:32].clone()
    weights = torch.linspace(0.1, 1.0, 32)
    batch.set("priority_weight", weights)
    weighted = loss(batch)["loss"]
    squared = batch["td_error"].reshape(-1)
    torch.testing.assert_close(weighted, (weights * squared).sum() / weights.sum())


# ---------------------------------------------------------------- goals and checkpoints
RUN = [
    "logger.wandb.mode=disabled",
    "checkpoint.every_frames=2000",
    "logger.every_frames=500",
    "eval.every_frames=500",
]


def test_a_goal_counts_only_when_held_out_episodes_confirm_it(tmp_path):
    """One lucky validation episode meets a goal that fresh episodes do not: the run records
    the first crossing and the confirmations tried, but no goal."""
    folder = tmp_path / "run"
    args = [
        "experiment=mars_rover_misstep_q_learning",
        f"run_dir={folder}",
        *RUN,
        "collector.total_frames=6000",
        "eval.episodes=1",  # on one world (eval.num_envs caps at the episodes asked for)
        "eval.num_envs=200",  # the 200 confirmation episodes played at once, not one by one
        "eval.confirm_episodes=200",
        "eval.goal_return=99",
        "eval.stop_at_goal=true",
    ]
    assert cli("train", *args) == 0
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["first_crossing/frames"] <= 6000 and summary["confirm/attempts"] >= 1
    assert "goal/frames" not in summary and summary["train/frames"] == 6000  # not stopped
    assert checkpoint.latest(folder / "checkpoints", "confirmed") is None
    metrics = (folder / "metrics.csv").read_text().splitlines()[0].split(",")
    assert "confirm/mean_return" in metrics


def test_a_confirmed_goal_delivers_its_checkpoint(tmp_path):
    folder = tmp_path / "run"
    args = [
        "experiment=mars_rover_q_learning",
        f"run_dir={folder}",
        *RUN,
        "collector.total_frames=20000",
        "eval.goal_return=50",
        "eval.stop_at_goal=true",
    ]
    assert cli("train", *args) == 0
    summary = json.loads((folder / "summary.json").read_text())
    confirmed = checkpoint.latest(folder / "checkpoints", "confirmed")
    assert confirmed is not None and summary["delivered/kind"] == "confirmed"
    assert summary["goal/frames"] == summary["delivered/frames"] < 20000  # stopped at the goal
    assert summary["goal/confirm_mean_return"] >= 50 and summary["goal/confirm_episodes"] == 100
    assert summary["eval/episodes"] == 100  # the final evaluation: test episodes
    assert checkpoint.delivered(folder / "checkpoints") == confirmed


def test_the_lab_criterion_alone_calls_for_the_confirmation(tmp_path):
    """eval.goal_on=train_last_100 (the lecture lab's "solved"): a validation that meets the
    goal earlier does not confirm it and stop the run; the confirmation follows the training
    episodes' last-100 average. The same run on goal_on=eval stops at that validation."""
    summaries = {}
    for mode in ("eval", "train_last_100"):
        folder = tmp_path / mode
        args = [
            "experiment=mars_rover_dqn",
            f"run_dir={folder}",
            *RUN,
            "collector.total_frames=3000",
            "eval.every_frames=64",
            "eval.goal_return=40",
            f"eval.goal_on={mode}",
            "eval.stop_at_goal=true",
        ]
        assert cli("train", *args) == 0
        summaries[mode] = json.loads((folder / "summary.json").read_text())
    validated, lab = summaries["eval"], summaries["train_last_100"]
    assert "solved/frames" in lab and "goal/frames" in validated and "goal/frames" in lab
    assert validated["goal/frames"] < lab["solved/frames"]  # a validation met it earlier
    assert lab["solved/frames"] <= lab["goal/frames"] == lab["train/frames"]  # not at it


def test_a_failed_lab_confirmation_is_tried_again_while_the_criterion_holds(tmp_path):
    """goal_on=train_last_100 on the Mars rover DQN: exploring episodes average 44 early while
    the greedy policy still scores 40, so the confirmation the criterion calls for fails; the
    validations after it, while the last 100 still average 44, call for new ones until the
    policy meets the goal on held-out episodes, and the run stops there."""
    folder = tmp_path / "run"
    args = [
        "experiment=mars_rover_dqn",
        f"run_dir={folder}",
        *RUN,
        "collector.total_frames=20000",
        "eval.goal_return=44",
        "eval.goal_on=train_last_100",
        "eval.stop_at_goal=true",
    ]
    assert cli("train", *args) == 0
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["solved/frames"] <= summary["first_crossing/frames"] < summary["goal/frames"]
    assert summary["goal/confirmations"] == summary["confirm/attempts"] >= 2
    assert summary["goal/frames"] == summary["train/frames"] < 20000  # stopped at the goal
    assert summary["delivered/kind"] == "confirmed" and summary["eval/mean_return"] >= 44
    with open(folder / "metrics.csv", newline="") as handle:
        tried = [r for r in csv.DictReader(handle) if r.get("confirm/mean_return")]
    assert len(tried) == summary["confirm/attempts"]
    assert float(tried[0]["confirm/mean_return"]) < 44 <= float(tried[-1]["confirm/mean_return"])


def test_the_best_checkpoint_is_kept_beside_the_latest(tmp_path):
    folder = tmp_path / "run"
    args = [
        "experiment=mars_rover_dqn",
        f"run_dir={folder}",
        *RUN,
        "collector.total_frames=3000",
        "checkpoint.keep=1",
        "eval.episodes=5",
        "eval.num_envs=5",
    ]
    assert cli("train", *args) == 0
    ckpts = folder / "checkpoints"
    best = checkpoint.load(checkpoint.latest(ckpts, "best"))
    assert len(checkpoint.list_checkpoints(ckpts)) == 1  # keep=1 for the rotation
    assert len(checkpoint.list_checkpoints(ckpts, "best")) == 1
    with open(folder / "metrics.csv", newline="") as handle:
        scores = [float(r["eval/mean_return"]) for r in csv.DictReader(handle)
                  if r.get("eval/mean_return")]  # fmt: skip
    assert best["score"]["eval/mean_return"] == pytest.approx(max(scores))  # the curve's best
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["delivered/kind"] == "best" and summary["delivered/frames"] == best["frames"]
    assert np.isfinite(summary["eval/mean_return_low"])


def test_the_lab_criterion_is_checked_at_every_episode_end():
    """The last-100 average is checked after each episode in the order they ended, and the
    frame is the one that episode ended on (not the next log row's)."""
    from rlpipe.parts.episodes import Window

    window = Window(solve_at=1.0)
    n, t = 2, 150
    done = torch.zeros(n, t, 1, dtype=torch.bool)
    done[0, ::3] = True  # env 0 ends an episode every 3 steps, env 1 every 2
    done[1, 1::2] = True
    reward = torch.zeros(n, t, 1)
    reward[0, ::3] = 3.0  # env 0's episodes return 3, env 1's 0
    batch = TensorDict({"next": {"done": done, "episode_reward": reward}}, [n, t])
    window.add_episodes(batch, frames_before=1000)
    ends = sorted([(k, 0) for k in range(0, t, 3)] + [(k, 1) for k in range(1, t, 2)])
    returns = [3.0 if env == 0 else 0.0 for _, env in ends]
    first = next(i for i in range(99, len(returns)) if np.mean(returns[i - 99 : i + 1]) >= 1.0)
    assert window.state.solved == (first + 1, 1000 + (ends[first][0] + 1) * n)
    assert window.episodes == len(ends)
