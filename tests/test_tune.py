"""`rlpipe tune`: bad search spaces are one line with nothing written; a 4-trial search killed
with SIGKILL mid-trial resumes without losing a finished trial and writes a best.yaml that
`rlpipe train preset=...` runs; the validation hook stops a run; the objective orders scores as
the protocol does; pruning from reported validations; `rlpipe report TUNE_DIR`."""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import launch
import optuna
import psutil
import pytest
import yaml

from conftest import cli
from rlpipe.run import checkpoint

FRAMES, EVERY = 10000, 2500
"""A trial's frames and its validations' interval (four validations: enough to prune)."""
SEARCH = [
    "experiment=gridworld_q_learning",
    f"collector.total_frames={FRAMES}",
    f"eval.every_frames={EVERY}",
    "eval.episodes=10",
    "eval.test_episodes=10",
    "logger.wandb.mode=disabled",
    "logger.progress=never",
]
SPACE = {
    "algo.lr": {"low": 0.01, "high": 0.5, "log": True},
    "algo.epsilon_end": {"low": 0.05, "high": 0.3},
    "algo.epsilon_decay_frames": {"choices": [2000, 10000]},
}

BAD_SPACES = [
    # (space, words the one error line must contain)
    ({"algo.lrr": {"low": 0.1, "high": 0.5}}, ["tune.space algo.lrr", "not a known key"]),
    ({"algo.lr": {"low": 0.5, "high": 0.1}}, ["algo.lr", "empty or inverted range", "low < high"]),
    ({"algo.lr": {"low": 0.3, "high": 0.3}}, ["algo.lr", "empty or inverted range"]),
    ({"algo.lr": {"type": "normal", "low": 0, "high": 1}}, ["not a distribution Optuna knows"]),
    ({"algo.lr": {"mean": 0.1, "sd": 0.01}}, ["not a distribution Optuna knows", "mean, sd"]),
    ({"algo.lr": {"choices": []}}, ["algo.lr", "is empty"]),
    ({"algo.lr": {"low": 0.0, "high": 0.5, "log": True}}, ["algo.lr", "low > 0 with log"]),
    ({"algo.lr": {"low": 0.1, "high": 2.0}}, ["tune.space algo.lr", "2.0", "(0.0, 1.0]"]),
    ({"algo.trace": {"choices": ["replacing", "dutch"]}}, ["algo.trace", "dutch"]),
    ({"algo.lr": 0.1}, ["algo.lr", "is not a distribution"]),
    ([], ["not a non-empty mapping"]),
]


@pytest.mark.parametrize(("space", "words"), BAD_SPACES, ids=[str(s) for s, _ in BAD_SPACES])
def test_a_bad_search_space_is_one_line_and_writes_nothing(space, words, in_tmp, capsys):
    (in_tmp / "space.yaml").write_text(yaml.safe_dump(space))
    code = cli("tune", *SEARCH, "tune.trials=2", "tune.space=space.yaml", "run_dir=search")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    for word in words:
        assert word in err[0], (word, err[0])
    assert not (in_tmp / "search").exists() and not (in_tmp / "runs").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["tune.trials=0"], ["tune.trials", ">= 1"]),
        (["tune.pruner=hyperband"], ["tune.pruner", "median, halving, none"]),
        (["tune.bogus=1"], ["tune.bogus", "trials, space"]),
        (["tune.space=missing.yaml"], ["tune.space", "cannot be read"]),
        (["experiment=mars_rover_dqn"], ["mars_rover_dqn", "no search space", "tune.space=FILE"]),
    ],
)
def test_bad_tune_options_are_one_line(args, words, in_tmp, capsys):
    code = cli("tune", *SEARCH, *args, "run_dir=search")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert all(word in err[0] for word in words), err[0]
    assert not (in_tmp / "search").exists()


def test_the_presets_spaces_fit_their_experiments():
    from rlpipe.config import TuneConfig
    from rlpipe.scale.tune import _space, check_space

    for experiment, batch in (
        ("lander_dqn", "algo.batch_size"),
        ("lunarlander_box2d_dqn", "algo.batch_size"),
        ("lander_pqn", "algo.minibatch_size"),
    ):
        space = _space(TuneConfig(), experiment)
        assert {p.key for p in space} >= {"algo.lr", batch}
        check_space(space, [f"experiment={experiment}"])
    # the paper's open points (issue 19): its task's readings, never its algorithm or grading
    space = _space(TuneConfig(), "paper_direct_landing")
    keys = {p.key for p in space}
    assert "+env.options.start_y" in keys and "+env.options.truncated_ends" in keys
    assert not any(k.startswith("algo.") or "_test" in k for k in keys)
    check_space(space, ["experiment=paper_direct_landing"])


def test_the_objective_orders_scores_as_the_protocol_does():
    from rlpipe.scale.tune_trials import objective

    assert objective((150.0,), 100) == 150.0
    # a higher success rate wins whatever the returns; equal rates go by mean return
    assert objective((0.51, -500.0), 100) > objective((0.50, 300.0), 100)
    assert objective((0.50, 120.0), 100) > objective((0.50, 110.0), 100)
    assert 0.5 < objective((0.50, 1e4), 100) < 0.51


def test_the_validation_hook_stops_a_run(in_tmp):
    from rlpipe.algos.registry import train_run
    from rlpipe.config import compose_run
    from rlpipe.run.session import observing_validations

    seen = []

    def hook(frames, best):
        seen.append((frames, best))
        return "pruned"

    composed = compose_run([*SEARCH, "run_dir=run"])
    with observing_validations(hook):
        assert train_run(composed) == 0
    summary = json.loads((in_tmp / "run" / "summary.json").read_text())
    assert len(seen) == 1 and seen[0][0] >= EVERY and len(seen[0][1]) == 1  # the first one
    assert summary["run/stopped_by"] == "pruned"
    assert summary["train/frames"] == seen[0][0] < FRAMES


def test_a_trial_below_the_median_is_pruned():
    from rlpipe.scale.tune_trials import Reporter

    study = optuna.create_study(direction="maximize", pruner=optuna.pruners.MedianPruner(1))
    good = study.ask()
    for frames, value in ((5000, 10.0), (10000, 20.0)):
        good.report(value, frames)
    study.tell(good, 20.0)
    reporter = Reporter(study.ask(), episodes=10)
    assert reporter(5000, (12.0,)) is None  # above the median at 5000 frames
    assert reporter(10000, (15.0,)) == "pruned"  # below it at 10000
    assert reporter.pruned_at == 10000 and reporter.best == (15.0,)


def _completed(root: Path) -> dict[int, tuple]:
    study = optuna.load_study(study_name=root.name, storage=f"sqlite:///{root / 'study.db'}")
    return {
        t.number: (t.state.name, t.value, dict(t.params))
        for t in study.get_trials()
        if t.state.name in ("COMPLETE", "PRUNED")
    }


@pytest.fixture(scope="module")
def killed_and_resumed(tmp_path_factory):
    """A 4-trial search SIGKILLed while its second trial runs, then resumed. The search holds
    the second trial's first checkpoint write (checkpoint.HOLD_WRITE): the kill always comes
    while that trial runs, after the first one finished."""
    tmp = tmp_path_factory.mktemp("tune")
    (tmp / "space.yaml").write_text(yaml.safe_dump(SPACE))
    root = tmp / "search"
    args = ["tune", *SEARCH, "tune.trials=4", "tune.space=space.yaml", f"run_dir={root}"]
    second = os.path.join("trials", "1", "checkpoints")  # HOLD_WRITE sees /1/FILE
    env = {**os.environ, checkpoint.HOLD_WRITE: "1:/1/"}
    process = launch.start(args, tmp, env, tmp / "stdout.txt", tmp / "stderr.txt")
    try:
        deadline = time.monotonic() + 120
        while not (root / second / checkpoint.HELD_MARK).exists():  # the second trial runs
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.05)
        before = _completed(root)
        os.kill(process.pid, signal.SIGKILL)
        assert process.wait(timeout=30) == -signal.SIGKILL
    finally:
        process.kill()
    # the resume runs here: the process that matters is the one killed
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = cli("tune", f"resume={root}")
    return tmp, root, before, (code, out.getvalue())


def test_a_killed_search_resumes_without_losing_a_finished_trial(killed_and_resumed):
    tmp, root, before, (code, out) = killed_and_resumed
    assert code == 0, out[-2000:]
    assert "trial 1 was cut off: it runs again" in out
    assert len(before) == 1 and 0 in before  # trial 0 was done when the kill came
    after = _completed(root)
    assert after[0] == before[0]  # the finished trial is kept as it was
    assert len(after) == 4 and 1 not in after  # four trials count, the cut-off one does not
    study = optuna.load_study(study_name=root.name, storage=f"sqlite:///{root / 'study.db'}")
    rerun = [t for t in study.trials if t.user_attrs.get("rerun_of") == 1]
    assert len(rerun) == 1 and rerun[0].params == study.trials[1].params
    assert study.trials[1].state.name == "FAIL"
    rows = (root / "trials.csv").read_text().splitlines()
    assert len(rows) == 1 + 5 and rows[2].startswith("1,cut_off,")


def test_best_yaml_is_a_preset_rlpipe_train_runs(killed_and_resumed):
    tmp, root, _, _ = killed_and_resumed
    preset = yaml.safe_load((root / "best.yaml").read_text())
    study = optuna.load_study(study_name=root.name, storage=f"sqlite:///{root / 'study.db'}")
    assert preset["about"]["trial"] == study.best_trial.number
    assert preset["about"]["objective"] == study.best_value
    assert cli("train", f"preset={root / 'best.yaml'}", f"run_dir={tmp / 'again'}") == 0
    config = yaml.safe_load((tmp / "again" / "config.yaml").read_text())
    assert config["algo"]["lr"] == pytest.approx(study.best_params["algo.lr"])
    assert config["algo"]["epsilon_decay_frames"] == study.best_params["algo.epsilon_decay_frames"]
    assert config["collector"]["total_frames"] == FRAMES


def test_report_of_a_search(killed_and_resumed, capsys):
    _, root, _, _ = killed_and_resumed
    assert cli("report", str(root)) == 0
    report = (root / "report" / "report.md").read_text()
    assert "5 trials" in report and "| 1 | cut_off |" in report
    for picture in ("objective.png", "importances.png", "best_mean_return.png"):
        assert (root / "report" / picture).stat().st_size > 1000, picture
    assert "## Parameter importances" in report and "`algo.lr`" in report


def parallel_search(folder: Path, backend: str) -> None:
    """tune.jobs=2: two workers (processes, or Ray tasks) on the one SQLite study. The search
    runs in this process; its workers are processes of their own (spawned, or Ray's)."""
    (folder / "space.yaml").write_text(yaml.safe_dump(SPACE))
    root = folder / "search"
    assert cli("tune", *SEARCH, f"collector.total_frames={FRAMES // 2}", "tune.trials=3",
               "tune.jobs=2", f"tune.backend={backend}", f"tune.space={folder / 'space.yaml'}",
               f"run_dir={root}") == 0  # fmt: skip
    study = optuna.load_study(study_name=root.name, storage=f"sqlite:///{root / 'study.db'}")
    finished = [t for t in study.trials if t.state.name in ("COMPLETE", "PRUNED")]
    assert len(finished) >= 3 and len(study.trials) <= 4  # at most one started past the count
    assert len({json.dumps(t.params, sort_keys=True) for t in study.trials}) == len(study.trials)
    for trial in finished:
        assert (root / "trials" / str(trial.number) / "summary.json").is_file()
    assert (root / "best.yaml").is_file() and not (root / "tune.lock").exists()


def test_parallel_trials_share_one_study(in_tmp):
    """Two worker processes; the same on Ray tasks: test_ray.py (on its module's Ray)."""
    parallel_search(in_tmp, "local")


def test_workers_stop_once_their_search_is_killed(tmp_path):
    """`rlpipe tune tune.jobs=2` SIGKILLed while its workers run trials: each worker (started by
    the forkserver, so not a child of the search) sees the search gone and stops after the
    trial it runs, well before the 40 trials asked for."""
    root = tmp_path / "search"
    (tmp_path / "space.yaml").write_text(yaml.safe_dump(SPACE))
    args = ["tune", *SEARCH, f"collector.total_frames={FRAMES // 2}", "tune.trials=40",
            "tune.jobs=2", "tune.space=space.yaml", f"run_dir={root}"]  # fmt: skip
    search = launch.start(args, tmp_path, dict(os.environ), tmp_path / "out", tmp_path / "err")
    try:
        deadline = time.monotonic() + 120
        while not (root / "trials.csv").exists():  # a worker has finished a trial
            assert time.monotonic() < deadline and search.poll() is None
            time.sleep(0.05)
        started = psutil.Process(search.pid).children(recursive=True)  # workers, forkserver
        assert len(started) >= 3, started
        os.kill(search.pid, signal.SIGKILL)
        assert search.wait(timeout=30) == -signal.SIGKILL
        _, alive = psutil.wait_procs(started, timeout=60)
        assert not alive, f"still running after their search was killed: {alive}"
    finally:
        search.kill()
    rows = (root / "trials.csv").read_text().splitlines()
    assert 1 < len(rows) < 1 + 10, rows  # a trial or a few, not the 40


def test_a_search_that_still_runs_is_not_resumed_twice(killed_and_resumed, capsys):
    import socket

    _, root, _, _ = killed_and_resumed
    # a live process whose command line names rlpipe holds the lock
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)", "rlpipe"])
    try:
        cmdline, deadline = Path(f"/proc/{holder.pid}/cmdline"), time.monotonic() + 30
        while b"rlpipe" not in cmdline.read_bytes():  # until the holder has exec'd
            assert time.monotonic() < deadline, "the lock holder never started"
            time.sleep(0.01)
        lock = {"host": socket.gethostname(), "pid": holder.pid}
        (root / "tune.lock").write_text(json.dumps(lock))
        before = {f: (root / f).read_text() for f in ("trials.csv", "tune.json")}
        assert cli("tune", f"resume={root}", "tune.trials=6") == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"being searched by process {holder.pid}" in err[0], err
        assert {f: (root / f).read_text() for f in before} == before
    finally:
        holder.kill()
        holder.wait()
        (root / "tune.lock").unlink(missing_ok=True)


@pytest.mark.parametrize("tune_json", [None, b"", b"\xff\xfe garbage", b"[1, 2]", b'{"seed": 1}'])
def test_resume_of_a_folder_that_is_no_search_is_one_line(tune_json, tmp_path, capsys):
    if tune_json is not None:
        (tmp_path / "tune.json").write_bytes(tune_json)
    before = sorted(tmp_path.iterdir())
    assert cli("tune", f"resume={tmp_path}") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a tune folder" in err[0], err
    assert sorted(tmp_path.iterdir()) == before
