"""Faults a run survives, each dealt to a real `rlpipe` process (tests/launch.py): kill -9 and
resume, a kill during a checkpoint write, SIGINT/SIGTERM, NaN losses, a full disk, an unreachable
W&B. What only reads what a fault left (the resumes, the uninterrupted references, a run that
skips its NaN batches) runs in this process: the CLI is the same, a process's start is not."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import launch
import pytest
import torch
import yaml

from conftest import cli
from rlpipe.run import checkpoint

DQN = [
    "experiment=mars_rover_dqn",
    "logger.every_frames=256",
    "checkpoint.every_frames=1024",
    "eval.every_frames=4096",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
    "logger.progress=never",
]
QUIET = {"WANDB_SILENT": "true", "MUJOCO_GL": "osmesa"}


def _env(env: dict | None) -> dict:
    return {**os.environ, **QUIET, **(env or {})}


def start(*args: str, cwd: Path, env: dict | None = None) -> launch.Launched:
    """`rlpipe ARGS` in the background in a process of its own (tests/launch.py: forked after
    rlpipe's imports), output to files in ``cwd``: no pipe can fill up."""
    return launch.start(list(args), cwd, _env(env), cwd / "stdout.txt", cwd / "stderr.txt")


def run(
    *args: str,
    cwd: Path,
    timeout: float = 300,
    env: dict | None = None,
    max_file_bytes: int | None = None,
) -> subprocess.CompletedProcess:
    """`start` waited for (killed on ``timeout``). ``max_file_bytes``: no file it writes may grow
    past that (RLIMIT_FSIZE binds root too, unlike chmod: writes past it fail with EFBIG, the way
    a full disk fails them with ENOSPC; Python ignores SIGXFSZ, so write() raises)."""
    out, err = cwd / "stdout.txt", cwd / "stderr.txt"
    return launch.run(list(args), cwd, _env(env), out, err, timeout, max_file_bytes)


def stderr_of(cwd: Path) -> str:
    return (cwd / "stderr.txt").read_text()


def error_lines(stderr: str) -> list[str]:
    """rlpipe's own error lines (TorchRL logs INFO lines to stderr too)."""
    return [line for line in stderr.splitlines() if line.startswith("rlpipe: error:")]


def wait_until(predicate, proc: launch.Launched, timeout: float = 120, poll: float = 0.02):
    """Poll ``predicate`` while ``proc`` runs; its first truthy value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        if proc.poll() is not None:
            raise AssertionError(f"rlpipe ended early ({proc.returncode}) before the condition")
        time.sleep(poll)
    proc.kill()
    raise AssertionError("timed out waiting for the run")


def checkpoint_frames(folder: Path) -> list[int]:
    return [int(p.stem.split("_")[1]) for p in checkpoint.list_checkpoints(folder / "checkpoints")]


def rows(path: Path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def steps(path: Path) -> list[int]:
    return [int(r["step"]) for r in rows(path)]


def without_time(row: dict) -> dict:
    """A metrics row without its wall-clock columns (time/*), which no seed fixes."""
    return {k: v for k, v in row.items() if not k.startswith("time/") and v != ""}


def test_kill_9_then_resume_continues_from_the_last_checkpoint(tmp_path):
    folder = tmp_path / "run"
    common = [*DQN, "checkpoint.replay_buffer=true", "checkpoint.keep=10"]
    proc = start(
        "train", *common, f"run_dir={folder}", "collector.total_frames=1000000", cwd=tmp_path
    )
    wait_until(lambda: any(f >= 2048 for f in checkpoint_frames(folder)), proc)
    proc.send_signal(signal.SIGKILL)
    assert proc.wait(timeout=30) == -signal.SIGKILL
    saved = checkpoint_frames(folder)[-1]  # what survives the kill
    before = {int(r["step"]): r for r in rows(folder / "metrics.csv")}
    wandb_id = json.loads((folder / "run.json").read_text())["wandb_id"]
    kept = tmp_path / "resumed_from.pt"
    shutil.copy(checkpoint.latest(folder / "checkpoints"), kept)
    total = saved + 3072

    # The same run without a kill, to the same total: what the resumed run must agree with.
    reference = tmp_path / "reference"
    assert (
        cli(
            "train",
            *common,
            f"run_dir={reference}",
            f"collector.total_frames={total}",
            "logger.wandb.mode=disabled",
        )
        == 0
    )
    expected = {int(r["step"]): r for r in rows(reference / "metrics.csv")}

    assert cli("train", f"resume={folder}", f"collector.total_frames={total}") == 0
    after = rows(folder / "metrics.csv")
    logged = [int(r["step"]) for r in after]
    # No duplicate and no missing step: the same logging grid as the uninterrupted run.
    assert logged == sorted(expected)
    for row in after:
        step = int(row["step"])
        if step <= saved:  # written before the kill: intact, and as the reference wrote them
            assert without_time(row) == without_time(expected[step]), step
            assert without_time(row) == without_time(before[step]), step
        else:  # after the resume: counters, epsilon and replay memory carried on
            for key in ("train/epsilon", "train/updates", "train/episodes"):
                if key == "train/episodes":
                    assert int(float(row[key])) > int(float(expected[saved][key])), step
                else:
                    assert row[key] == expected[step][key], (step, key)
    summary = json.loads((folder / "summary.json").read_text())
    assert (
        summary["train/frames"]
        == json.loads((reference / "summary.json").read_text())["train/frames"]
    )
    # The optimizer carried on: Adam's step count at the end is the uninterrupted run's.
    final = checkpoint.load(checkpoint.latest(folder / "checkpoints"))
    ref_final = checkpoint.load(checkpoint.latest(reference / "checkpoints"))
    assert final["run"]["progress"]["resumes"] == 1
    final, ref_final = final["modules"], ref_final["modules"]
    adam_steps = [int(s["step"]) for s in final["optimizer"]["state"].values()]
    assert adam_steps == [int(s["step"]) for s in ref_final["optimizer"]["state"].values()]
    # The replay memory carried on: it holds frames from before the kill too.
    assert final["replay"]["_storage"]["_len"] == min(total, 10_000) > total - saved
    _assert_restores_everything(folder, kept)
    # The same W&B run: run.json keeps its id and both offline runs carry it.
    assert json.loads((folder / "run.json").read_text())["wandb_id"] == wandb_id
    offline = sorted((folder / "wandb").glob("offline-run-*"))
    assert len(offline) == 2 and all(p.name.endswith(wandb_id) for p in offline)


def _assert_restores_everything(folder: Path, path: Path) -> None:
    """What resume does with the checkpoint (the run state into a RunState, its modules into
    freshly built parts by checkpoint.load_modules) gives back the counters, the networks, the
    target network (not a copy of the online one), the optimizer, epsilon, the replay memory
    and the training worlds' generators."""
    from rlpipe.parts import exploration, losses, nets, replay
    from rlpipe.parts.update import linear_lr
    from rlpipe.run import worlds
    from rlpipe.run.progress import RunState
    from rlpipe.run.session import compose_resume

    cfg = compose_resume(str(folder), []).cfg
    payload = checkpoint.load(path)
    state = RunState()
    state.load_state_dict(payload["run"])
    assert state.state_dict() == payload["run"]
    assert state.progress.frames == payload["frames"] and len(state.recent) == 100
    env = worlds.training_env(cfg)
    actor = nets.q_actor(cfg.algo, env)
    loss = losses.dqn_loss(cfg.algo, actor)
    optim = losses.optimizer(cfg.algo, loss)
    modules = {
        "actor": actor,
        "loss": loss,
        "optimizer": optim,
        "schedule": linear_lr(optim, cfg.algo.lr, cfg.algo.lr_end, cfg),
        "exploration": exploration.Epsilon(exploration.egreedy(cfg.algo, env)),
        "replay": replay.replay_buffer(cfg.algo, cfg.collector.total_frames),
        "env_generators": worlds.Generators(env),
    }
    saved = payload["modules"]
    assert set(saved) == set(modules)  # every module dqn.train names
    checkpoint.load_modules(modules, saved, path)
    again = {name: module.state_dict() for name, module in modules.items()}
    for key, value in saved["loss"].items():
        assert torch.equal(again["loss"][key], value), key
    online = [v for k, v in saved["loss"].items() if k.startswith("value_network")]
    target = [v for k, v in saved["loss"].items() if k.startswith("target_value")]
    assert target and any(not torch.equal(a, b) for a, b in zip(online, target))
    assert again["optimizer"]["state"][0]["step"] == saved["optimizer"]["state"][0]["step"] > 0
    assert again["schedule"] == saved["schedule"]
    assert again["exploration"]["eps"] == saved["exploration"]["eps"] < cfg.algo.epsilon_start
    assert saved["env_generators"]["states"]  # the training worlds continue their stream
    assert len(modules["replay"]) == saved["replay"]["_storage"]["_len"] > 0


PQN = [
    "experiment=lander_pqn",
    "env.num_envs=4",
    "env.max_steps=100",
    "collector.frames_per_batch=128",
    "collector.total_frames=4096",
    "algo.minibatch_size=32",
    "algo.epochs=1",
    "logger.every_frames=256",
    "checkpoint.every_frames=1024",
    "checkpoint.keep=10",
    "eval.every_frames=100000000",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
    "eval.video_episodes=0",
    "logger.progress=never",
    "logger.wandb.mode=disabled",
]


def test_pqn_kill_9_then_resume_continues_its_schedules_and_optimizer(tmp_path):
    """PQN killed after a checkpoint and resumed: the rows up to it are an uninterrupted run's,
    and after it epsilon, the learning rate and the update count follow the same schedule (the
    episodes are new ones: the worlds start afresh from their saved generators)."""
    folder, reference = tmp_path / "run", tmp_path / "reference"
    proc = start("train", *PQN, f"run_dir={folder}", cwd=tmp_path)
    wait_until(lambda: any(f >= 2048 for f in checkpoint_frames(folder)), proc, poll=0.005)
    proc.send_signal(signal.SIGKILL)
    assert proc.wait(timeout=30) == -signal.SIGKILL
    saved = checkpoint_frames(folder)[-1]
    assert saved < 4096
    assert cli("train", *PQN, f"run_dir={reference}") == 0
    expected = {int(r["step"]): r for r in rows(reference / "metrics.csv")}
    assert cli("train", f"resume={folder}") == 0
    after = rows(folder / "metrics.csv")
    assert [int(r["step"]) for r in after] == sorted(expected)
    resumed = [r for r in after if int(r["step"]) > saved and r.get("train/epsilon")]
    assert resumed
    for row in after:
        step = int(row["step"])
        if step <= saved:
            assert without_time(row) == without_time(expected[step]), step
    for row in resumed:
        for key in ("train/epsilon", "train/lr", "train/updates"):
            assert row[key] == expected[int(row["step"])][key], (row["step"], key)
    final = checkpoint.load(checkpoint.latest(folder / "checkpoints"))
    ref_final = checkpoint.load(checkpoint.latest(reference / "checkpoints"))["modules"]
    steps_of = [int(s["step"]) for s in final["modules"]["optimizer"]["state"].values()]
    assert steps_of == [int(s["step"]) for s in ref_final["optimizer"]["state"].values()]
    assert final["run"]["progress"]["resumes"] == 1 and final["modules"]["env_generators"]
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["train/frames"] == 4096


def test_kill_during_a_checkpoint_write_keeps_the_previous_one(tmp_path):
    """SIGKILL while a checkpoint (the replay buffer included) is being saved: the temporary
    file is left, the previous checkpoint is intact and loads, and resume works (and removes the
    partial file). The run holds its second write after the first bytes (checkpoint.HOLD_WRITE),
    so the kill always lands inside the write."""
    folder = tmp_path / "run"
    args = [
        *DQN,
        "checkpoint.replay_buffer=true",
        "collector.init_random_frames=100000000",  # collect only: no learning needed here
        "checkpoint.every_frames=1024",
        "eval.every_frames=100000000",
        "logger.wandb.mode=disabled",
    ]
    proc = start(
        "train",
        *args,
        f"run_dir={folder}",
        "collector.total_frames=10000000",
        cwd=tmp_path,
        env={checkpoint.HOLD_WRITE: "2"},
    )
    ckpts = folder / "checkpoints"
    wait_until(lambda: (ckpts / checkpoint.HELD_MARK).exists(), proc)
    assert checkpoint.latest(ckpts) is not None  # the first write completed
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    partial = list(ckpts.glob(".step_*.tmp"))
    assert len(partial) == 1, partial
    good = checkpoint.latest(ckpts)
    payload = checkpoint.load(good, "mars_rover_dqn")
    assert payload["frames"] == int(good.stem.split("_")[1])
    with pytest.raises(Exception):  # noqa: B017 - whatever torch says, the partial file is junk
        torch.load(partial[0], weights_only=False)

    total = payload["frames"] + 2048
    assert cli("train", f"resume={folder}", f"collector.total_frames={total}") == 0
    assert not list(ckpts.glob(".step_*.tmp"))
    assert checkpoint.load(checkpoint.latest(ckpts))["frames"] >= total
    assert json.loads((folder / "summary.json").read_text())["train/frames"] >= total


def killed_in_a_write(args: list[str], folder: Path, cwd: Path, hold: str) -> Path:
    """``rlpipe train`` into ``folder``, killed with SIGKILL inside the checkpoint write that
    ``RLPIPE_HOLD_CHECKPOINT_WRITE=hold`` holds; the run's checkpoints folder."""
    proc = start("train", *args, f"run_dir={folder}", cwd=cwd, env={checkpoint.HOLD_WRITE: hold})
    ckpts = folder / "checkpoints"
    wait_until(lambda: (ckpts / checkpoint.HELD_MARK).exists(), proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    return ckpts


def test_a_kill_before_any_step_checkpoint_resumes_from_the_best_one(tmp_path):
    """Killed after its first best checkpoints (validations), during its first step checkpoint
    write: resume continues from the newest checkpoint of any kind, and metrics.csv goes on
    from that frame, with the steps of an uninterrupted run."""
    folder, reference = tmp_path / "run", tmp_path / "reference"
    args = [*DQN, "eval.every_frames=512", "checkpoint.every_frames=2048"]
    args += ["logger.wandb.mode=disabled", "collector.total_frames=3072"]
    ckpts = killed_in_a_write(args, folder, tmp_path, "1:/step_")
    assert checkpoint.latest(ckpts) is None  # no step checkpoint: only best ones
    newest = checkpoint.newest(ckpts)
    assert newest.name.startswith("best_")
    saved = checkpoint.load(newest)["frames"]
    assert 512 <= saved < 2048
    assert cli("train", f"resume={folder}") == 0
    assert cli("train", *args, f"run_dir={reference}") == 0
    logged = steps(folder / "metrics.csv")
    assert logged == steps(reference / "metrics.csv")  # forward only, none lost or repeated
    resumed = json.loads((folder / "summary.json").read_text())
    uninterrupted = json.loads((reference / "summary.json").read_text())
    assert resumed["train/frames"] == uninterrupted["train/frames"] == 3072


def test_a_kill_before_the_first_checkpoint_starts_over(tmp_path):
    """Killed while its first checkpoint is being written (held after its first bytes,
    checkpoint.HOLD_WRITE), so that no checkpoint exists but metrics.csv has rows: resume
    removes the partial file, starts over from frame 0 with metrics.csv emptied, and ends with
    the rows and frames of an uninterrupted run."""
    folder, reference = tmp_path / "run", tmp_path / "reference"
    args = [*DQN, "logger.wandb.mode=disabled", "collector.total_frames=2048"]
    ckpts = killed_in_a_write(args, folder, tmp_path, "1")
    assert checkpoint.newest(ckpts) is None and list(ckpts.glob(".step_*.tmp"))
    assert steps(folder / "metrics.csv") == [256, 512, 768, 1024]  # flushed before the write
    assert cli("train", f"resume={folder}") == 0
    assert cli("train", *args, f"run_dir={reference}") == 0
    assert not list(ckpts.glob(".step_*.tmp"))
    after, expected = rows(folder / "metrics.csv"), rows(reference / "metrics.csv")
    assert [without_time(r) for r in after] == [without_time(r) for r in expected]
    resumed = json.loads((folder / "summary.json").read_text())
    assert resumed["train/frames"] == 2048
    final = checkpoint.load(checkpoint.latest(ckpts))["run"]["progress"]
    assert final["resumes"] == 0  # nothing to resume from: a new start


@pytest.mark.parametrize(
    ("sig", "experiment"),
    [
        (signal.SIGINT, "mars_rover_dqn"),
        (signal.SIGTERM, "mars_rover_dqn"),
        (signal.SIGTERM, "mars_rover_q_learning"),
    ],
    ids=["sigint-dqn", "sigterm-dqn", "sigterm-q_learning"],
)
def test_signal_writes_a_final_checkpoint_and_summary(sig, experiment, tmp_path):
    folder = tmp_path / "run"
    args = [f"experiment={experiment}", *DQN[1:], "logger.wandb.mode=disabled"]
    total = 100_000_000
    proc = start(
        "train", *args, f"run_dir={folder}", f"collector.total_frames={total}", cwd=tmp_path
    )
    wait_until(lambda: checkpoint_frames(folder), proc)
    proc.send_signal(sig)
    code = proc.wait(timeout=120)
    assert code == {signal.SIGINT: 130, signal.SIGTERM: 143}[sig]
    assert "Traceback" not in stderr_of(tmp_path)
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["run/interrupted_by"] == signal.Signals(sig).name
    assert 0 < summary["train/frames"] < total
    last = checkpoint.latest(folder / "checkpoints")
    assert checkpoint.load(last, experiment)["frames"] == summary["train/frames"]
    assert max(steps(folder / "metrics.csv")) <= summary["train/frames"]


NAN_DQN = [*DQN, "logger.wandb.mode=disabled", "algo.lr=1e30", "algo.max_grad_norm=null"]


def test_nonfinite_loss_stops_naming_step_and_metric(tmp_path):
    """An absurd learning rate makes the Q-values overflow: the run stops with exit 1 and one
    line naming the frame and the metric; the checkpoint from before the blow-up is kept."""
    folder = tmp_path / "run"
    result = run(
        "train",
        *NAN_DQN,
        f"run_dir={folder}",
        "checkpoint.every_frames=256",
        "collector.total_frames=4096",
        cwd=tmp_path,
    )
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    (line,) = error_lines(result.stderr)
    assert "at frame" in line and "loss/td is" in line and "on_nonfinite=skip" in line
    frame = int(line.split("at frame ")[1].split(":")[0])
    last = checkpoint.latest(folder / "checkpoints")
    assert str(last) in line
    payload = checkpoint.load(last, "mars_rover_dqn")
    assert payload["frames"] < frame
    assert all(torch.isfinite(v).all() for v in payload["modules"]["actor"].values())
    assert not (folder / "summary.json").exists()


def test_nonfinite_loss_skips_the_batch_when_asked(tmp_path):
    folder = tmp_path / "run"
    assert cli("train", *NAN_DQN, f"run_dir={folder}", "algo.on_nonfinite=skip",
               "collector.total_frames=2048") == 0  # fmt: skip
    skipped = [float(r["train/skipped_batches"] or 0) for r in rows(folder / "metrics.csv")]
    assert max(skipped) > 0
    assert json.loads((folder / "summary.json").read_text())["train/frames"] >= 2048


def test_full_disk_is_one_clear_error_and_no_corrupt_file(tmp_path):
    """Files may not grow past 200 kB (a full disk, as root or not): the first checkpoint with the
    replay buffer cannot be written; the run ends with one line and every file left is whole."""
    folder = tmp_path / "run"
    result = run(
        "train",
        *DQN,
        "logger.wandb.mode=disabled",
        "checkpoint.replay_buffer=true",
        f"run_dir={folder}",
        "collector.total_frames=4096",
        cwd=tmp_path,
        max_file_bytes=200_000,
    )
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    (line,) = error_lines(result.stderr)
    assert "cannot write" in line and "step_" in line and "File too large" in line
    assert not [p for p in folder.rglob("*") if p.name.endswith(".tmp")]
    yaml.safe_load((folder / "config.yaml").read_text())
    json.loads((folder / "run.json").read_text())
    with open(folder / "metrics.csv", newline="") as handle:
        table = list(csv.reader(handle))
    assert len(table) > 1 and all(len(r) == len(table[0]) for r in table)
    for path in checkpoint.list_checkpoints(folder / "checkpoints"):
        checkpoint.load(path, "mars_rover_dqn")


def test_unreachable_wandb_falls_back_to_offline(tmp_path):
    """Online W&B with nothing listening at the server address: the run starts offline after the
    init timeout, finishes, and writes its CSV; the offline run keeps the id in run.json."""
    folder = tmp_path / "run"
    t0 = time.monotonic()
    result = run(
        "train",
        "experiment=mars_rover_value_iteration",
        f"run_dir={folder}",
        "logger.wandb.mode=online",
        cwd=tmp_path,
        timeout=90,
        env={
            "WANDB_BASE_URL": "http://127.0.0.1:9",
            "WANDB_API_KEY": "0" * 40,
            "RLPIPE_WANDB_INIT_TIMEOUT": "2",
        },
    )
    assert result.returncode == 0, result.stderr
    assert time.monotonic() - t0 < 60
    assert "W&B online run could not start" in result.stderr
    assert len(rows(folder / "metrics.csv")) > 0
    assert "eval/mean_return" in json.loads((folder / "summary.json").read_text())
    wandb_id = json.loads((folder / "run.json").read_text())["wandb_id"]
    assert list((folder / "wandb").glob(f"offline-run-*-{wandb_id}"))
