"""Videos are an extra: a renderer that cannot start or fails costs a run its videos, never its
result (real `rlpipe` processes with renderers that cannot start)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import torch

from conftest import rlpipe
from rlpipe.envs import LanderEnv
from rlpipe.run.evaluate import recorded_episodes, run_episodes

TINY_LANDER = [
    "experiment=lander_dqn",
    "collector.total_frames=1000",
    "collector.init_random_frames=500",
    "algo.updates_per_batch=1",
    "algo.compile=false",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
    "eval.every_frames=500",
    "eval.video_episodes=2",
    "checkpoint.every_frames=500",
    "logger.every_frames=500",
    "logger.wandb.mode=offline",
]
BROKEN_RENDERERS = {
    "glfw without a display": {"MUJOCO_GL": "glfw"},
    "an unknown MUJOCO_GL": {"MUJOCO_GL": "no-such-renderer"},
    "egl against an osmesa PyOpenGL": {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "osmesa"},
}


REPORTED = "glfw without a display"
"""The setting whose run is also reported: the report of a run without videos draws no frame
strip and renders nothing, whatever the renderer (rlpipe.analysis.sections)."""


def _broken_env(setting: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "PYOPENGL_PLATFORM")}
    return {**env, **BROKEN_RENDERERS[setting], "WANDB_SILENT": "true"}


@pytest.fixture(scope="module")
def broken_runs(tmp_path_factory):
    """setting -> its `rlpipe train` (the finished process and its run folder), trained on first
    use: the report test reads the run its setting's test trained, whichever runs first."""
    done = {}

    def run(setting: str):
        if setting not in done:
            cwd = tmp_path_factory.mktemp("broken")
            folder = cwd / "run"
            train = rlpipe(
                "train", *TINY_LANDER, f"run_dir={folder}", cwd=cwd, env=_broken_env(setting)
            )
            done[setting] = (train, folder)
        return done[setting]

    return run


@pytest.mark.parametrize("setting", list(BROKEN_RENDERERS))
def test_a_run_whose_renderer_cannot_start_ends_well_without_videos(setting, broken_runs):
    done, folder = broken_runs(setting)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    warnings = [line for line in done.stderr.splitlines() if "videos skipped" in line]
    assert len(warnings) == 1, done.stderr[-2000:]
    assert "fix:" in warnings[0]
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["eval/episodes"] == 3 and np.isfinite(summary["eval/mean_return"])
    assert "fix:" in summary["video/skipped"]
    assert list((folder / "checkpoints").glob("step_*.pt"))
    assert (folder / "metrics.csv").read_text().count("\n") >= 2
    assert list((folder / "wandb").glob("offline-run-*/*.wandb"))
    assert not list(folder.glob("videos/*.mp4"))


def test_the_report_of_a_run_without_videos_says_why_it_has_no_frame_strip(broken_runs):
    done, folder = broken_runs(REPORTED)
    assert done.returncode == 0, done.stderr[-2000:]
    env = _broken_env(REPORTED)
    report = rlpipe("report", str(folder), "episodes=2", cwd=folder.parent, env=env)
    assert report.returncode == 0, report.stderr[-2000:]
    text = (folder / "report" / "report.md").read_text()
    assert "No frame strip: no evaluation video: the run recorded none" in text
    assert "g0_landings.png" in text  # everything else is drawn


def test_a_renderer_failing_mid_evaluation_costs_only_the_frames(tmp_path):
    env = LanderEnv(num_envs=4, seed=0, max_steps=40)
    calls = {"n": 0}

    def flaky(index: int) -> np.ndarray:
        calls["n"] += 1
        if calls["n"] > 5:
            raise RuntimeError("GL context lost")
        return np.zeros((8, 8, 3), dtype=np.uint8)

    def idle(td):
        return td.set("action", torch.zeros(4, dtype=torch.int64))

    stats = run_episodes(env, idle, episodes=6, record=2, render=flaky)
    plain = run_episodes(LanderEnv(num_envs=4, seed=0, max_steps=40), idle, episodes=6)
    assert stats.frames == [] and "GL context lost" in stats.render_error
    assert np.array_equal(stats.returns, plain.returns)  # the same episodes, all of them
    env.draw = lambda snapshot: flaky(0)  # the same failure on the recording's drawing thread
    calls["n"] = 0
    recorded = recorded_episodes(env, idle, 6, 2, tmp_path / "videos", "final")
    assert recorded.videos == [] and "GL context lost" in recorded.skipped
    assert len(recorded.stats.returns) == 6


MUJOCO_FIRST = """
import mujoco  # before rlpipe: MuJoCo picks GLFW, which has no display here
import rlpipe
from rlpipe.run.video import renderer_problem
problem = renderer_problem()
print(problem)
"""


def test_mujoco_imported_before_rlpipe_is_a_named_problem_not_an_abort(tmp_path):
    """In a notebook that imports torchrl (which imports mujoco) before rlpipe, MuJoCo has
    chosen GLFW before rlpipe set MUJOCO_GL=osmesa; rendering there aborted the process. Now the
    renderer check (which every video and frame strip asks first) names the cause and the fix."""
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MUJOCO_GL")}
    env.pop("PYOPENGL_PLATFORM", None)
    done = subprocess.run(
        [sys.executable, "-c", MUJOCO_FIRST],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    line = done.stdout.strip().splitlines()[-1]
    assert "MuJoCo was imported before MUJOCO_GL=osmesa" in line and "glfw" in line, line
    assert "fix: import rlpipe before torchrl or mujoco" in line
