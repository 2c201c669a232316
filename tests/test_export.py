"""`rlpipe export`, `rlpipe record`, `rlpipe play`: exported TorchScript and ONNX policies give
`rlpipe eval`'s actions on 1000 observations recorded from real test episodes, in fresh
processes that import neither rlpipe nor TorchRL (a DQN lander run, a PQN lander run, a PPO
continuous lander run, a finite-world run); `rlpipe record` writes a playable mp4 of the frame
count its episodes make (DQN and PQN); bad input is one line with nothing written."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from conftest import cli, rlpipe

QUIET = ["logger.wandb.mode=disabled", "logger.progress=never", "eval.video_episodes=0"]
SMALL_EVAL = [
    "eval.episodes=5",
    "eval.num_envs=5",
    "eval.test_episodes=5",
    "eval.confirm_episodes=5",
]
RUNS = {
    "dqn": [
        "experiment=lander_dqn",
        "collector.total_frames=3000",
        "collector.init_random_frames=500",
        "algo.compile=false",
        "algo.updates_per_batch=2",
        "eval.every_frames=1500",
    ],
    "ppo_continuous": [
        "experiment=lander_ppo_continuous",
        "collector.total_frames=4096",
        "eval.every_frames=2048",
    ],
    "gridworld": ["experiment=gridworld_q_learning", "collector.total_frames=20000"],
    "pqn": [
        "experiment=lander_pqn",
        "env.num_envs=8",
        "collector.total_frames=2048",
        "collector.frames_per_batch=256",
        "algo.minibatch_size=64",
        "eval.every_frames=1024",
    ],
}
OBSERVATIONS = 1000
FORBIDDEN = ("rlpipe", "torchrl", "tensordict")
TORCHSCRIPT = """
import sys, numpy as np, torch
policy = torch.jit.load(sys.argv[1])
with torch.no_grad():
    actions = policy(torch.from_numpy(np.load(sys.argv[2]))).numpy()
np.save(sys.argv[3], actions)
print(sorted({m.split(".")[0] for m in sys.modules} & {"rlpipe", "torchrl", "tensordict"}))
"""
ONNX = """
import sys, numpy as np, onnxruntime
session = onnxruntime.InferenceSession(sys.argv[1], providers=["CPUExecutionProvider"])
np.save(sys.argv[3], session.run(["action"], {"observation": np.load(sys.argv[2])})[0])
print(sorted({m.split(".")[0] for m in sys.modules} & {"rlpipe", "torchrl", "tensordict", "torch"}))
"""


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("export")
    for name, args in RUNS.items():
        assert cli("train", *args, *QUIET, *SMALL_EVAL, f"run_dir={root / name}") == 0, name
    return root


@torch.no_grad()
def recorded(run_dir: Path) -> tuple[TensorDict, torch.Tensor]:
    """1000 observations from real episodes of the run's test env (rlpipe eval's policy acting),
    and the actions rlpipe eval's policy takes on them."""
    from rlpipe.analysis.policies import run_policy

    _, env, policy = run_policy(str(run_dir), num_envs=10)
    rows, td = [], env.reset()
    while sum(r.shape[0] for r in rows) < OBSERVATIONS:
        rows.append(td.select("observation", "state", "action_mask", strict=False).clone())
        _, td = env.step_and_maybe_reset(policy(td))
    env.close()
    seen = torch.cat(rows)[:OBSERVATIONS]
    return seen, policy(seen.clone())["action"]


def _fresh(script: str, model: Path, observations: np.ndarray, tmp: Path) -> tuple:
    np.save(tmp / "obs.npy", observations)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run(
        [sys.executable, "-c", script, str(model), str(tmp / "obs.npy"), str(tmp / "act.npy")],
        capture_output=True,
        text=True,
        cwd=tmp,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return np.load(tmp / "act.npy"), done.stdout.strip().splitlines()[-1]


@pytest.mark.parametrize("name", sorted(RUNS))
def test_exported_policies_act_as_rlpipe_eval_outside_rlpipe(name, runs, tmp_path, capsys):
    run = runs / name
    seen, expected = recorded(run)
    observations = seen["observation"].numpy()
    assert observations.shape[0] == OBSERVATIONS
    assert len(np.unique(observations.reshape(OBSERVATIONS, -1), axis=0)) > 1
    assert cli("export", str(run), "format=torchscript") == 0
    actions, imported = _fresh(TORCHSCRIPT, run / "export" / "policy.pt", observations, tmp_path)
    assert imported == "[]"  # neither rlpipe nor TorchRL nor tensordict in that process
    np.testing.assert_array_equal(actions, expected.numpy())  # bit for bit
    pytest.importorskip("onnxruntime")
    assert cli("export", str(run), "format=onnx") == 0
    actions, imported = _fresh(ONNX, run / "export" / "policy.onnx", observations, tmp_path)
    assert imported == "[]"  # not even torch
    if expected.dtype.is_floating_point:  # another runtime's kernels: equal to float rounding
        np.testing.assert_allclose(actions, expected.numpy(), rtol=0, atol=1e-6)
    else:
        np.testing.assert_array_equal(actions, expected.numpy())
    meta = json.loads((run / "export" / "export.json").read_text())
    assert meta["files"] == {"torchscript": "policy.pt", "onnx": "policy.onnx"}
    assert meta["versions"]["torch"] == torch.__version__
    assert meta["checkpoint"]["choice"] == "delivered"
    assert len(meta["action"]["meanings"]) == (2 if "continuous" in name else meta["action"]["n"])
    assert len(meta["observation"]["names"]) == observations.shape[-1]


def test_export_of_a_named_checkpoint_to_a_file(runs, tmp_path):
    out = tmp_path / "latest.pt"
    assert (
        cli("export", str(runs / "dqn"), "format=torchscript", "checkpoint=latest", f"out={out}")
        == 0
    )
    meta = json.loads((tmp_path / "export.json").read_text())
    assert out.stat().st_size > 1000 and meta["checkpoint"]["kind"] == "step"
    summary = json.loads((runs / "dqn" / "summary.json").read_text())
    assert meta["checkpoint"]["frames"] == summary["train/frames"]  # the newest, not the best


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["format=tflite"], ["format", "tflite", "torchscript, onnx"]),
        ([], ["needs format=torchscript or format=onnx"]),
        (["format=onnx", "checkpoint=confirmed"], ["no confirmed checkpoint"]),
        (["format=onnx", "colour=red"], ["colour", "format, checkpoint, out"]),
    ],
)
def test_bad_export_input_is_one_line(args, words, runs, capsys):
    before = sorted(p.name for p in (runs / "dqn").rglob("*"))
    assert cli("export", str(runs / "dqn"), *args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(word in err[0] for word in words), err
    assert sorted(p.name for p in (runs / "dqn").rglob("*")) == before


@pytest.mark.parametrize("name", ["dqn", "pqn"])
def test_record_writes_a_playable_mp4_of_its_episodes(name, runs, renderer, tmp_path, capsys):
    import imageio.v2 as imageio

    from rlpipe.analysis.evaluation import evaluate_run
    from rlpipe.analysis.record import HOLD_SECONDS

    out = tmp_path / "two.mp4"
    assert cli("record", str(runs / name), "episodes=2", f"out={out}") == 0
    said = capsys.readouterr().out
    lengths = evaluate_run(str(runs / name), episodes=2)["eval/mean_length"] * 2
    fps = 50  # the land task's control rate
    expected = int(lengths) + 2 * (1 + round(HOLD_SECONDS * fps))  # start, steps, held end
    reader = imageio.get_reader(out)
    frames = [frame for frame in reader]
    assert reader.get_meta_data()["fps"] == fps
    assert len(frames) == expected and f"({expected} frames)" in said
    assert frames[0].shape == (400, 600, 3)
    assert frames[0][:14, :200].max() > 200 and frames[0][:14, :200].min() < 30  # the text band


def test_record_without_a_renderer_is_one_line_and_no_file(runs, tmp_path):
    out = tmp_path / "none.mp4"
    done = rlpipe("record", str(runs / "dqn"), f"out={out}", cwd=tmp_path, env={"MUJOCO_GL": "x"})
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert "cannot render" in done.stderr and "MUJOCO_GL" in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_record_and_play_need_the_lander(runs, capsys):
    assert cli("record", str(runs / "gridworld")) == 2
    assert "needs a MuJoCo env" in capsys.readouterr().err


def test_play_without_a_display_is_one_line(runs, monkeypatch, capsys):
    # in-process: play reads the display variables when it is called (a real process's
    # stderr holding nothing else: test_report's and test_bad_input's real-process tests)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    capsys.readouterr()
    assert cli("play", str(runs / "dqn")) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "rlpipe: error: rlpipe play needs a display (DISPLAY is not set); allowed: a desktop "
        "session or ssh -X, or `rlpipe record RUN_DIR` for an mp4 of the same episodes"
    ]
