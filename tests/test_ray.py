"""collector.backend=ray, sweep.backend=ray and tune.backend=ray on a local Ray instance started
as rlpipe starts one (loopback, this machine's CPUs but at least 2, a small object store): 2
remote collectors (TorchRL's RayCollector) train a tiny lander_dqn end to end with the learner's
weights pushed to them, a 2-job sweep runs as Ray tasks, and so do a search's 2 parallel trial
workers. Skipped where Ray is not installed (it is the extra rlpipe[distributed]; CI installs
it)."""

from __future__ import annotations

import csv
import json

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'rlpipe[distributed]')")

from conftest import SCALED_RUN, check_weights_reach_workers, cli  # noqa: E402
from rlpipe.scale.collectors import ray_init_config  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    """One Ray instance for the module, started with the arguments rlpipe starts its own with
    (no address: a local instance); rlpipe uses a Ray already started in its process and leaves
    it running, so this fixture is the one that stops it. One instance, and its worker processes
    (Ray reuses a task's worker for later tasks), serve every test here."""
    config = ray_init_config(None, min_cpus=2)
    assert "address" not in config, "RAY_ADDRESS is set: these tests start a local Ray"
    ray.init(**config)
    yield
    ray.shutdown()
    assert not ray.is_initialized()


def test_learner_weights_reach_ray_actors_only_when_pushed():
    check_weights_reach_workers(
        ["collector.backend=ray", "collector.workers=2", "collector.sync=true"],
        max_stale_batches=0,
    )


def test_two_ray_collectors_train_end_to_end(tmp_path):
    folder = tmp_path / "run"
    run = [*SCALED_RUN, "collector.backend=ray", "collector.workers=2", "collector.sync=false"]
    assert cli("train", *run, "collector.total_frames=512", f"run_dir={folder}") == 0
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["train/frames"] == 512 and summary["train/updates"] > 0
    with open(folder / "metrics.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [int(r["step"]) for r in rows] == [128, 256, 384, 512]
    assert [int(r["train/weight_pushes"]) for r in rows] == [2, 4, 6, 8]  # every batch
    assert ray.is_initialized()  # the module's instance, left as it was found


def test_a_two_job_sweep_runs_as_ray_tasks(tmp_path, capsys):
    root = tmp_path / "sweep"
    tiny = [o for o in SCALED_RUN if not o.startswith("experiment=")]
    assert cli("train", "-m", "experiment=lander_dqn", "seed=0,1", "sweep.backend=ray",
               "collector.total_frames=256", *tiny, f"run_dir={root}") == 0  # fmt: skip
    sweep = json.loads((root / "sweep.json").read_text())
    assert sweep["sweep"]["backend"] == "ray" and len(sweep["jobs"]) == 2
    for seed in (0, 1):
        summary = json.loads((root / str(seed) / "summary.json").read_text())
        assert summary["train/frames"] == 256
        assert f"seed: {seed}\n" in (root / str(seed) / "config.yaml").read_text()
    out = capsys.readouterr().out
    assert "[sweep 2/2]" in out and "exit 0: experiment=lander_dqn seed=" in out


def test_parallel_trials_share_one_study_as_ray_tasks(in_tmp):
    """`rlpipe tune tune.jobs=2 tune.backend=ray`: its two workers are Ray tasks."""
    from test_tune import parallel_search

    parallel_search(in_tmp, "ray")
    assert ray.is_initialized()  # the module's instance, left as it was found
