"""Same seed and config: the same metrics.csv, also from a fresh process; another seed: another
run. One short run of each algorithm family (the tabular learners are in test_runs.py).

Columns ``time/*`` (wall-clock: fps, elapsed seconds) are excluded: no seed can fix them."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from conftest import cli, rlpipe

TINY = [
    "logger.wandb.mode=disabled",
    "logger.progress=never",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
]
FAMILIES = {
    # dynamic programming: the sweeps are seed-free; the evaluation in the slippery world is not
    "dp": ["experiment=mars_rover_misstep_value_iteration"],
    # on the walker's model estimated from seeded rollouts: another seed, another model
    "walker_dp": [
        "experiment=walker_mujoco_policy_iteration",
        "env.model_frames=800",
        "eval.video_episodes=0",
    ],
    "dqn": [
        "experiment=mars_rover_dqn",
        "collector.total_frames=1536",
        "logger.every_frames=256",
        "eval.every_frames=768",
    ],
    "reinforce": [
        "experiment=walker_reinforce",
        "collector.total_frames=3000",
        "eval.every_frames=1000",
        "eval.stop_at_goal=false",
    ],
    "ppo": [
        "experiment=lander_ppo",
        "env.num_envs=2",
        "collector.total_frames=512",
        "collector.frames_per_batch=256",
        "algo.minibatch_size=64",
        "algo.epochs=2",
        "logger.every_frames=256",
        "eval.every_frames=512",
        "eval.video_episodes=0",
        "env.max_steps=100",
    ],
    "pqn": [
        "experiment=lander_pqn",
        "env.num_envs=4",
        "collector.total_frames=512",
        "collector.frames_per_batch=128",
        "algo.minibatch_size=32",
        "logger.every_frames=128",
        "eval.every_frames=256",
        "eval.video_episodes=0",
        "env.max_steps=100",
    ],
    "walker_ppo": [
        "experiment=walker_mujoco_ppo_continuous",
        "env.num_envs=4",
        "collector.total_frames=512",
        "collector.frames_per_batch=256",
        "algo.minibatch_size=64",
        "algo.epochs=2",
        "logger.every_frames=256",
        "eval.every_frames=512",
        "eval.video_episodes=0",
    ],
}


def _metrics(folder: Path) -> list[dict]:
    with open(folder / "metrics.csv", newline="") as handle:
        return [
            {k: v for k, v in row.items() if not k.startswith("time/")}
            for row in csv.DictReader(handle)
        ]


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_metrics_other_seed_different(family, tmp_path):
    args = [*FAMILIES[family], *TINY]
    assert cli("train", *args, f"run_dir={tmp_path / 'a'}", "seed=0") == 0
    again = rlpipe("train", *args, f"run_dir={tmp_path / 'b'}", "seed=0", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert cli("train", *args, f"run_dir={tmp_path / 'c'}", "seed=1") == 0
    first = _metrics(tmp_path / "a")
    assert len(first) > 1
    assert first == _metrics(tmp_path / "b")  # another process: nothing rides on process state
    assert first != _metrics(tmp_path / "c")
