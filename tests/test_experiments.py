"""Every experiment preset runs end to end with tiny overrides, and every config key of every
schema the presets use is read by something."""

from __future__ import annotations

import dataclasses
import json

import pytest

from conftest import cli
from rlpipe.config import compose_run, options, tracking_reads, untracked

TINY = [
    "collector.total_frames=600",
    "logger.every_frames=200",
    "eval.every_frames=300",
    "checkpoint.every_frames=300",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
    "logger.wandb.mode=disabled",
]
VARIANTS = [(name, []) for name in options("experiment")] + [
    # paths the presets leave untouched, so that every key is exercised
    (
        "mars_rover_value_iteration",
        ["logger.wandb.mode=offline", "logger.wandb.entity=null", "logger.progress=always"],
    ),
    ("mars_rover_q_learning", ["eval.goal_return=50", "eval.stop_at_goal=true"]),
    ("gridworld_sarsa_lambda", ["algo.trace=replacing"]),
    ("gridworld_policy_evaluation", ["algo.method=exact", "algo.policy=optimal"]),
    ("gridworld_td0", ["algo.policy=optimal"]),
    (
        "mars_rover_dqn",
        [
            "algo.prioritized=true",
            "algo.target_update=hard",
            "algo.optimizer=adamw",
            "algo.n_step=3",
            "algo.dueling=true",
        ],
    ),
    (
        "mars_rover_dqn",
        [
            "algo.epsilon_schedule=episode",
            "algo.train_on=episode_end",
            "algo.optimizer=adadelta",
            "algo.loss=l2",
            "algo.double_dqn=false",
        ],
    ),
    (
        "walker_reinforce",
        ["env.observation=index", "algo.baseline=true", "algo.max_grad_norm=1.0"],
    ),
    ("lander_ppo", ["algo.anneal_lr=true", "algo.critic_loss=smooth_l1"]),
    ("lander_dqn", ["collector.workers=2", "collector.sync=false"]),
    ("mars_rover_dqn", ["device=auto"]),  # cpu here: no GPU
    ("walker_mujoco_ppo", ["env.max_steps=20", "+env.options.vary_physics=false"]),
]
DONE: set[int] = set()


@pytest.mark.parametrize(
    "index", range(len(VARIANTS)), ids=[" ".join([n, *o]) for n, o in VARIANTS]
)
def test_experiment_runs_end_to_end(index, tmp_path):
    name, extra = VARIANTS[index]
    folder = tmp_path / "run"
    with tracking_reads():
        assert cli("train", f"experiment={name}", f"run_dir={folder}", *TINY, *extra) == 0
    summary = json.loads((folder / "summary.json").read_text())
    assert "eval/mean_return" in summary and "time/total_s" in summary
    assert (folder / "config.yaml").exists() and (folder / "metrics.csv").exists()
    assert any((folder / "checkpoints").iterdir())
    DONE.add(index)


def _schemas_in(node, found: set[type]) -> None:
    if dataclasses.is_dataclass(node):
        found.add(type(node))
        for f in dataclasses.fields(node):
            _schemas_in(getattr(node, f.name), found)


def test_every_config_key_is_read_by_something():
    """A key nothing reads is a lie in the config (TorchRL's DQN example has one)."""
    if len(DONE) < len(VARIANTS):
        pytest.skip("needs every experiment run above in this session")
    used: set[type] = set()
    with untracked():
        for name, extra in VARIANTS:
            _schemas_in(compose_run([f"experiment={name}", *extra]).cfg, used)
    with tracking_reads() as reads:
        unread = sorted(
            f"{schema.__name__}.{f.name}"
            for schema in used
            for f in dataclasses.fields(schema)
            if (schema.__name__, f.name) not in reads
        )
    assert not unread, f"config keys read by nothing: {unread}"
