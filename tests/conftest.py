"""Shared fixtures: every test runs in its own folder, W&B stays quiet and offline.

Scheduling (`make test` runs pytest-xdist with ``--dist loadgroup``): a test that uses a
module-scoped fixture is grouped with the other users of it in its module, so that the fixture is
built once, on one worker; every other test is scheduled on its own. Tests start heaviest first,
by the durations in tests/durations.json (``pytest --store-durations`` rewrites it), so that no
worker is left with a long test at the end; under pytest-randomly (``-p randomly``) the order is
random instead. A test that hits the timeout (pytest-timeout, pyproject.toml) fails with its
stack, and the processes it started end with it.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import psutil
import pytest

os.environ.setdefault("WANDB_SILENT", "true")
os.environ.setdefault("MUJOCO_GL", "osmesa")
import launch  # noqa: E402 - after MUJOCO_GL: it imports rlpipe

REPO = Path(__file__).resolve().parents[1]
DURATIONS = Path(__file__).with_name("durations.json")
UNMEASURED_S = 1.0
"""The guess for a test tests/durations.json does not know yet."""


# ---------------------------------------------------------------- scheduling and timeouts
def pytest_addoption(parser):
    parser.addoption(
        "--store-durations",
        action="store_true",
        help="write each test's duration (setup, call and teardown) to tests/durations.json",
    )


def _module_fixture(item) -> bool:
    info = getattr(item, "_fixtureinfo", None)
    return info is not None and any(
        defs[-1].scope == "module" for defs in info.name2fixturedefs.values() if defs
    )


def pytest_collection_modifyitems(config, items):
    for item in items:
        if _module_fixture(item):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
    if config.pluginmanager.hasplugin("randomly"):
        return  # pytest-randomly has shuffled them
    known = json.loads(DURATIONS.read_text()) if DURATIONS.exists() else {}
    cost = {item.nodeid: known.get(item.nodeid, UNMEASURED_S) for item in items}
    groups: dict[str, float] = {}
    for item in items:
        for mark in item.iter_markers("xdist_group"):
            groups[mark.args[0]] = groups.get(mark.args[0], 0.0) + cost[item.nodeid]

    def weight(item) -> float:  # a group's tests stay together, weighed as one
        marks = list(item.iter_markers("xdist_group"))
        return groups[marks[0].args[0]] if marks else cost[item.nodeid]

    items.sort(key=weight, reverse=True)  # stable: a module's order within its weight


_measured: dict[str, float] = {}


def pytest_runtest_logreport(report):
    if os.environ.get("PYTEST_XDIST_WORKER") is None:  # the controller, or a run without xdist
        _measured[report.nodeid] = _measured.get(report.nodeid, 0.0) + report.duration


def pytest_sessionfinish(session):
    if session.config.getoption("--store-durations") and not hasattr(session.config, "workerinput"):
        ordered = dict(
            sorted(((k, round(v, 1)) for k, v in _measured.items()), key=lambda kv: -kv[1])
        )
        DURATIONS.write_text(json.dumps(ordered, indent=0) + "\n")


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    """A test that times out takes the processes it started with it (runs, Ray workers)."""
    me = psutil.Process()
    before = {p.pid for p in me.children(recursive=True)}
    try:
        return (yield)
    except BaseException as err:
        if "Timeout" in f"{type(err).__name__}: {err}":
            started = [p for p in me.children(recursive=True) if p.pid not in before]
            for process in started:
                with contextlib.suppress(psutil.Error):
                    process.kill()
            psutil.wait_procs(started, timeout=10)
        raise


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run inside a fresh folder (so runs/ and wandb/ land there)."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def rlpipe(
    *args: str, cwd: Path, timeout: float = 600, env: dict | None = None
) -> subprocess.CompletedProcess:
    """`rlpipe ARGS` in a process of its own, with ``env`` over this one's environment: a child
    of the server that has imported rlpipe (tests/launch.py), or, with an environment rlpipe's
    imports read, the console script in a new Python."""
    full_env = {**os.environ, **(env or {})}
    if launch.fresh_needed(env):
        return subprocess.run(
            [launch.EXE, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout,
            env=full_env,
        )  # fmt: skip
    with tempfile.TemporaryDirectory() as outputs:
        out, err = Path(outputs, "stdout"), Path(outputs, "stderr")
        return launch.run(list(args), cwd, full_env, out, err, timeout)


@pytest.fixture(autouse=True)
def _bench_runs_forked(monkeypatch):
    """A benchmark's training runs (bench.common.run_command: the real `rlpipe train` command)
    start as `rlpipe` does here, in a child of the server that has imported rlpipe."""
    from bench import common

    def run_command(command: list[str]) -> None:
        assert command[0] == launch.EXE, command
        done = rlpipe(*command[1:], cwd=Path.cwd())
        if done.returncode:
            raise subprocess.CalledProcessError(
                done.returncode, command, done.stdout.encode(), done.stderr.encode()
            )

    monkeypatch.setattr(common, "run_command", run_command)


@pytest.fixture
def renderer() -> None:
    """For tests that need MuJoCo's off-screen renderer: skipped, with the reason, where none
    can start; under CI (CI=true) that is a failure, so CI always exercises video."""
    from rlpipe.run.video import renderer_problem

    problem = renderer_problem()
    if problem is None:
        return
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"CI must render, and the renderer cannot start: {problem}")
    pytest.skip(f"no off-screen renderer: {problem}")


def cli(*args: str) -> int:
    """Run the CLI in-process (fast); returns its exit code."""
    from rlpipe.cli import main

    return main(list(args))


# ---------------------------------------------------------------- scaled-out collection
SCALED_RUN = [
    "experiment=lander_dqn",
    "env.num_envs=2",
    "collector.frames_per_batch=64",
    "collector.init_random_frames=128",
    "algo.compile=false",
    "algo.batch_size=32",
    "algo.updates_per_batch=1",
    "logger.every_frames=128",
    "eval.every_frames=256",
    "checkpoint.every_frames=256",
    "eval.episodes=2",
    "eval.test_episodes=2",
    "eval.confirm_episodes=2",
    "eval.num_envs=2",
    "eval.video_episodes=0",
    "logger.wandb.mode=disabled",
    "logger.progress=never",
]
"""A tiny lander_dqn that learns (a few updates) on 2 worlds per worker."""


def check_weights_reach_workers(overrides: list[str], max_stale_batches: int):
    """Workers act on their own copy of the policy: a change of the learner's weights (and of
    its epsilon) reaches them at a push and not before. ``max_stale_batches``: batches holding
    actions of the old weights that may still arrive after the push, which is what the weight
    scheme allows. Sync collection: 0. Async local workers: one per worker; the push
    (SharedMemWeightSyncScheme, sync=True) returns only when every worker has acknowledged the
    new weights, and applies them between two policy calls, so each worker holds at most one
    batch with old actions: the one waiting in the queue, or the one it is collecting (partly
    old). Those batches may come in any order across workers. Returns the config and the first
    batch."""
    import torch
    from tensordict.nn import TensorDictSequential

    from rlpipe.config import compose_run
    from rlpipe.parts import exploration, nets
    from rlpipe.run import worlds
    from rlpipe.run.progress import Progress
    from rlpipe.scale import collectors

    cfg = compose_run([*SCALED_RUN, *overrides]).cfg
    env = worlds.with_episode_returns(worlds.make_env(cfg.env, seed=cfg.seed))
    actor = nets.q_actor(cfg.algo, env)
    explore = exploration.egreedy(cfg.algo, env)  # epsilon 1: uniformly random actions
    policy = TensorDictSequential(actor, explore)
    collector = collectors.collector(cfg, env, policy, Progress())
    weights = collectors.WeightSync(cfg.collector, collector, policy)
    batches = iter(collector)
    try:
        first = next(batches)
        assert first.numel() == cfg.collector.frames_per_batch
        # the learner turns greedy and prefers action 2, but does not push yet
        with torch.no_grad():
            for param in actor.parameters():
                param.zero_()
            actor.module[0].module.advantage.bias[2] = 1.0
        explore.eps.fill_(0.0)
        stale = [next(batches) for _ in range(2)]
        assert all(len(b["action"].unique()) > 1 for b in stale), "a change leaked unpushed"
        weights.after_batch()  # sync_every_batches=1: pushes now
        assert weights.pushes == 1
        # Batches of several workers interleave: a worker's batch from the old weights may come
        # in after another worker's first batch from the new ones. What must hold: at most
        # max_stale_batches old-weight batches after the push, all others from the new ones (a
        # worker the push missed would keep sending old-weight batches: about half of the 8
        # batches past the stale ones; a push that did not wait for the acknowledgements lets a
        # worker start one more rollout on the old weights).
        greedy = [bool((next(batches)["action"] == 2).all()) for _ in range(max_stale_batches + 8)]
        assert greedy.count(False) <= max_stale_batches, greedy
    finally:
        collector.shutdown()
    return cfg, first


# ---------------------------------------------------------------- scripted lander touchdowns
#: The paper's neutral action (engines off, no turn) for one lander, and its gravity (px/s^2).
NEUTRAL = np.array([0])
PAPER_GRAVITY_PX = 50.0


def scripted_landing(feet_px: float, vy_px: float, tilt_deg: float = 0.0, **options):
    """A direct-landing lander whose lowest foot is ``feet_px`` above the ground, falling at
    ``vy_px`` (px/s, negative down), tilted ``tilt_deg`` counter-clockwise, not turning."""
    from rlpipe.envs.lander.core import LanderBatch
    from rlpipe.envs.lander.paper import UNITS_PER_PX

    batch = LanderBatch(1, "direct_landing", seed=0, **options)
    batch.reset()
    physics = batch.physics
    qpos = np.array([[0.0, 1.0, np.deg2rad(tilt_deg), *physics.leg_rest]])
    qpos[0, 1] += feet_px * UNITS_PER_PX - physics.feet(qpos)[1][0]
    qvel = np.array([[0.0, vy_px * UNITS_PER_PX, 0.0, 0.0, 0.0]])
    physics.set_state(np.array([0]), qpos, qvel)
    return batch


def impact_speed_px(feet_px: float, vy_px: float) -> float:
    """Free fall from ``feet_px`` up at ``vy_px``: the speed (px/s) at the ground."""
    return math.sqrt(vy_px**2 + 2 * PAPER_GRAVITY_PX * feet_px)


def step_until_touchdown(batch, limit: int = 40):
    """Step ``batch`` (one lander) engines off until its episode ends; that step's result."""
    for _ in range(limit):
        result = batch.step(NEUTRAL)
        if result.terminated[0]:
            return result
    raise AssertionError("no touchdown")
