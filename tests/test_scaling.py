"""collector.workers > 1 on this machine (TorchRL's MultiSyncCollector / MultiAsyncCollector):
each worker its own seeded env and its own policy copy, the learner's weights pushed every K
batches, frames counted, resume; and the errors of collector options that do not fit."""

from __future__ import annotations

import csv
import json

import pytest

from conftest import SCALED_RUN, check_weights_reach_workers, cli
from rlpipe.run import worlds
from rlpipe.scale import collectors


@pytest.mark.parametrize("sync", [True, False], ids=["sync", "async"])
def test_learner_weights_reach_local_workers_only_when_pushed(sync):
    cfg, first = check_weights_reach_workers(
        ["collector.workers=2", f"collector.sync={str(sync).lower()}"],
        max_stale_batches=0 if sync else 2,  # async: one batch per worker (see the check)
    )
    if sync:  # each worker steps its own stream; worker 0 the worlds of a workers=1 run
        n = cfg.env.num_envs
        assert first.shape == (2 * n, 16)  # [workers * envs, time]: 64 frames a batch
        start = first["observation"][:, 0]
        assert not start[:n].allclose(start[n:])
        alone = worlds.training_env(cfg).reset()["observation"]
        assert start[:n].allclose(alone)
        second = worlds.training_env(cfg, worker=1).reset()["observation"]
        assert start[n:].allclose(second)


def _rows(folder):
    with open(folder / "metrics.csv") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.parametrize("sync", [True, False], ids=["sync", "async"])
def test_two_local_workers_train_end_to_end_and_resume(sync, tmp_path):
    folder = tmp_path / "run"
    run = [*SCALED_RUN, "collector.workers=2", f"collector.sync={str(sync).lower()}"]
    assert cli("train", *run, "collector.total_frames=512", "collector.sync_every_batches=2",
               f"run_dir={folder}") == 0  # fmt: skip
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["train/frames"] == 512 and summary["train/updates"] > 0
    rows = _rows(folder)
    assert [int(r["step"]) for r in rows] == [128, 256, 384, 512]
    # 64 frames a batch, a push every 2 batches
    assert [int(r["train/weight_pushes"]) for r in rows] == [1, 2, 3, 4]
    # resumed: the workers restart from the checkpoint's learner, the count goes on
    assert cli("train", f"resume={folder}", "collector.total_frames=768") == 0
    resumed = json.loads((folder / "summary.json").read_text())
    assert resumed["train/frames"] == 768
    assert resumed["train/updates"] > summary["train/updates"]
    assert [int(r["step"]) for r in _rows(folder)][-2:] == [640, 768]


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["collector.ray_address=auto"], "collector.ray_address='auto' is set but"),
        (["experiment=lander_ppo", "collector.workers=2"], "collector.workers=2 serves algo dqn"),
        (
            ["collector.workers=2", "collector.sync=false", "algo.train_on=episode_end"],
            "collector.sync=False does not fit",
        ),
        (["collector.workers=3", "collector.frames_per_batch=64"], "frames_per_batch=64 does not"),
        (["collector.workers=0"], "collector.workers=0 is out of range"),
        (["collector.backend=slurm"], "collector.backend='slurm' is out of range"),
    ],
)
def test_collector_options_that_do_not_fit_are_refused(overrides, message, tmp_path, capsys):
    folder = tmp_path / "run"
    assert cli("train", "experiment=lander_dqn", *overrides, f"run_dir={folder}") == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
    assert not folder.exists()


def test_ray_backend_without_ray_is_one_line_before_any_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(collectors, "ray_installed", lambda: False)
    folder = tmp_path / "run"
    assert cli("train", "experiment=lander_dqn", "collector.backend=ray", f"run_dir={folder}") == 2
    assert cli("train", "-m", "experiment=lander_dqn", "seed=0,1", "sweep.backend=ray",
               f"run_dir={folder}") == 2  # fmt: skip
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [
        "rlpipe: error: collector.backend='ray' needs Ray, which is not installed; allowed: "
        f"local, or install the extra ({collectors.INSTALL_RAY})",
        "rlpipe: error: sweep.backend='ray' needs Ray, which is not installed; allowed: "
        f"local, or install the extra ({collectors.INSTALL_RAY})",
    ]
    assert not folder.exists()


@pytest.mark.parametrize(
    "option, message",
    [
        (
            "sweep.backend=slurm",
            "sweep.backend='slurm' is out of range; allowed: one of local, ray",
        ),
        ("sweep.cpus_per_job=0", "sweep.cpus_per_job=0.0 is out of range"),
        ("sweep.cpus_per_job=many", "sweep.cpus_per_job='many' has the wrong type"),
        ("sweep.nodes=2", "sweep.nodes='2' is unknown; allowed: the keys of sweep"),
    ],
)
def test_bad_sweep_options_are_one_line(option, message, tmp_path, capsys):
    folder = tmp_path / "sweep"
    assert cli("train", "-m", "experiment=lander_dqn", "seed=0,1", option, f"run_dir={folder}") == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
    assert not folder.exists()
