"""Same seed and config: the same metrics.csv, also from another process; another seed: another
run. One short run of each algorithm family (the tabular learners are in test_runs.py).

Columns ``time/*`` (wall-clock: fps, elapsed seconds) are excluded: no seed can fix them."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import cli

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


FRESH = """
import json, os, sys, traceback
from rlpipe.cli import main  # `rlpipe train`'s imports, paid once for every family
codes = {}
for family, args in json.loads(sys.argv[1]).items():
    pid = os.fork()
    if pid == 0:  # a process of its own, in the state `rlpipe train` has after its imports
        try:
            code = main(["train", *args])
        except BaseException:
            traceback.print_exc()
            code = 1
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    codes[family] = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
print(json.dumps(codes))
"""
"""Trains each family's seed-0 run in a process of its own: one fresh Python imports rlpipe (the
torch, tensordict and torchrl imports cost seconds a process) and forks a child per family."""


def _args(family: str) -> list[str]:
    return [*FAMILIES[family], *TINY]


@pytest.fixture(scope="module")
def fresh(request, tmp_path_factory) -> dict:
    """The seed-0 run of each family this session tests, each in a process other than the
    tests' (the children of one new process): their exit codes by family, the folder holding a
    run per family, and the stderr of them all."""
    mine = [item for item in request.session.items if item.module is request.module]
    wanted = {item.callspec.params["family"] for item in mine if hasattr(item, "callspec")}
    root = tmp_path_factory.mktemp("fresh")
    runs = {f: [*_args(f), f"run_dir={root / f}", "seed=0"] for f in FAMILIES if f in wanted}
    done = subprocess.run(
        [sys.executable, "-c", FRESH, json.dumps(runs)],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=900,
        env=os.environ,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    codes = json.loads(done.stdout.strip().splitlines()[-1])
    return {"codes": codes, "root": root, "stderr": done.stderr}


def _metrics(folder: Path) -> list[dict]:
    with open(folder / "metrics.csv", newline="") as handle:
        return [
            {k: v for k, v in row.items() if not k.startswith("time/")}
            for row in csv.DictReader(handle)
        ]


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_metrics_other_seed_different(family, tmp_path, fresh):
    args = _args(family)
    assert cli("train", *args, f"run_dir={tmp_path / 'a'}", "seed=0") == 0
    assert fresh["codes"][family] == 0, fresh["stderr"][-3000:]
    assert cli("train", *args, f"run_dir={tmp_path / 'c'}", "seed=1") == 0
    first = _metrics(tmp_path / "a")
    assert len(first) > 1
    # another process (a fresh one's child): nothing rides on process state
    assert first == _metrics(fresh["root"] / family)
    assert first != _metrics(tmp_path / "c")
