"""`rlpipe report` on real tiny runs: the files it must write, a sweep's mean-and-band against
hand-made metrics, the W&B fallback, and bad input (one line, exit 2, nothing written)."""

from __future__ import annotations

import csv
import json
import re
import shutil
import statistics
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from scipy.stats import trim_mean

from conftest import cli, rlpipe
from rlpipe.analysis.plots_finite import greedy_path
from rlpipe.envs import CartoonWalker
from rlpipe.envs.cartoon_walker import transitions
from rlpipe.run.reading import load_run

QUIET = ["logger.wandb.mode=disabled"]
LANDER_TINY = [
    "experiment=lander_dqn",
    "collector.total_frames=2000",
    "collector.init_random_frames=500",
    "algo.updates_per_batch=1",
    "algo.compile=false",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
    "eval.every_frames=1000",
    "eval.video_episodes=1",
    "logger.every_frames=500",
]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> Path:
    """Tiny real runs: a lander DQN run (with its W&B offline files), finite-world runs, and a
    sweep of three seeds."""
    root = tmp_path_factory.mktemp("report_runs")
    assert cli("train", *LANDER_TINY, f"run_dir={root / 'lander'}") == 0
    for name in ("gridworld_value_iteration", "walker_policy_iteration", "mars_rover_dqn"):
        extra = ["collector.total_frames=1000"] if name == "mars_rover_dqn" else []
        assert cli("train", f"experiment={name}", f"run_dir={root / name}", *QUIET, *extra) == 0
    sweep = [
        "experiment=mars_rover_q_learning",
        "seed=0,1,2",
        "collector.total_frames=1500",
        "logger.every_frames=500",
        *QUIET,
    ]
    assert cli("train", "-m", *sweep, f"run_dir={root / 'sweep'}") == 0
    return root


def _images(report_md: Path) -> list[Path]:
    names = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report_md.read_text())
    return [report_md.parent / name for name in names]


def _curves(path: Path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_lander_report_writes_curves_landings_and_frames(runs, capsys, renderer):
    run = runs / "lander"
    assert cli("report", str(run), "episodes=4") == 0
    report = run / "report" / "report.md"
    assert str(report) in capsys.readouterr().out
    names = {p.name for p in _images(report)}
    for expected in ("eval_return", "success_rate", "loss", "epsilon", "fps", "g0_landings"):
        assert f"{expected}.png" in names, expected
    assert "g0_frames.png" in names
    for image in _images(report):
        pixels = imread(image)
        assert pixels.ndim == 3 and min(pixels.shape[:2]) > 50, image
    text = report.read_text()
    assert "4 greedy test episodes" in text and "touched down" in text
    # A single run: its curve is its own metrics, with no band.
    data = load_run(run)
    logged = data.curve("eval/mean_return")
    rows = [r for r in _curves(run / "report" / "curves.csv") if r["metric"] == "eval/mean_return"]
    assert [float(r["step"]) for r in rows] == logged[0].tolist()
    assert [float(r["mean"]) for r in rows] == pytest.approx(logged[1].tolist())
    assert all(r["low"] == r["mean"] == r["high"] and r["runs"] == "1" for r in rows)


@pytest.mark.parametrize(
    "name", ["gridworld_value_iteration", "walker_policy_iteration", "mars_rover_dqn"]
)
def test_finite_report_draws_the_tables_on_the_world(runs, name):
    run = runs / name
    assert cli("report", str(run)) == 0
    report = run / "report" / "report.md"
    names = {p.name for p in _images(report)}
    assert {"g0_q_table.png", "g0_policy.png", "eval_return.png"} <= names
    assert all(p.is_file() for p in _images(report))
    summary = load_run(run).summary
    values = np.max(np.array(summary["result/Q"], dtype=float), axis=1)
    table = report.read_text().split("```")[1]
    for value in values:
        assert f"{value:.2f}" in table


def test_finite_run_without_tables_is_drawn_from_its_checkpoint(runs, tmp_path):
    """A run that keeps no Q-table (as a policy-gradient run) is drawn from its checkpoint's
    policy, its values solved from the world's model: for policy iteration's policy they are
    the values policy iteration itself reached."""
    copy = tmp_path / "walker"
    shutil.copytree(runs / "walker_policy_iteration", copy, ignore=shutil.ignore_patterns("report"))
    summary = json.loads((copy / "summary.json").read_text())
    kept = {k: v for k, v in summary.items() if not k.startswith("result/")}
    (copy / "summary.json").write_text(json.dumps(kept))
    assert cli("report", str(copy)) == 0
    text = (copy / "report" / "report.md").read_text()
    assert "delivered greedy policy" in text
    assert (copy / "report" / "g0_policy.png").is_file()
    row = next(line for line in text.splitlines() if line.startswith("V "))
    assert [float(v) for v in row.split()[1:]] == pytest.approx(summary["result/V"], abs=0.01)


def test_walker_gait_follows_the_policy_round_a_closed_cycle(runs):
    policy = load_run(runs / "walker_policy_iteration").summary["result/policy"]
    way_in, cycle = greedy_path(CartoonWalker(), policy)
    trans = transitions()
    path = [*way_in, *cycle, cycle[0]]
    assert len(cycle) == len(set(cycle)) >= 2
    for state, following in zip(path, path[1:]):
        assert trans[state][policy[state]] == following


def test_sweep_curve_is_the_iqm_and_interval_of_its_runs(runs, tmp_path):
    sweep = tmp_path / "sweep"
    shutil.copytree(runs / "sweep", sweep)
    # Hand-made metrics: run 2 skips step 200 (interpolated there) and runs on to 400
    # (outside the common range); eval values only on some rows; a fourth run makes the
    # interquartile mean differ from the mean.
    made = {
        "0": [(100, 1.0, ""), (200, 2.0, 10.0), (300, 4.0, "")],
        "1": [(100, 3.0, 20.0), (200, 5.0, ""), (300, 5.0, 30.0)],
        "2": [(100, 2.0, 15.0), (300, 9.0, 40.0), (400, 7.0, "")],
        "3": [(100, 100.0, 0.0), (200, 100.0, 0.0), (300, 100.0, 0.0)],
    }
    shutil.copytree(sweep / "0", sweep / "3")
    jobs = json.loads((sweep / "sweep.json").read_text())
    jobs["jobs"].append({**jobs["jobs"][0], "run_dir": str(sweep / "3")})
    (sweep / "sweep.json").write_text(json.dumps(jobs))
    for run, rows in made.items():
        with open(sweep / run / "metrics.csv", "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["step", "train/episode_return", "eval/mean_return"])
            writer.writerows(rows)
    assert cli("report", str(sweep)) == 0
    curves = _curves(sweep / "report" / "curves.csv")
    train = [r for r in curves if r["metric"] == "train/episode_return"]
    by_step = {
        100: [1.0, 3.0, 2.0, 100.0],
        200: [2.0, 5.0, (2.0 + 9.0) / 2, 100.0],
        300: [4.0, 5.0, 9.0, 100.0],
    }
    assert [float(r["step"]) for r in train] == list(by_step)
    for row, values in zip(train, by_step.values()):
        iqm = trim_mean(values, 0.25)  # the middle two of four
        assert float(row["mean"]) == pytest.approx(iqm)
        assert float(row["mean"]) < statistics.mean(values)  # the outlier run counts less
        assert min(values) <= float(row["low"]) <= iqm <= float(row["high"]) <= max(values)
        assert row["runs"] == "4" and row["group"] == "mars_rover_q_learning"
    evals = [r for r in curves if r["metric"] == "eval/mean_return"]
    # Eval rows: run 0 has one value (step 200), so the common range is that step alone, where
    # run 1 is interpolated between 20 (100) and 30 (300) and run 2 between 15 and 40.
    assert [float(r["step"]) for r in evals] == [200.0]
    assert float(evals[0]["mean"]) == pytest.approx(trim_mean([10.0, 25.0, 27.5, 0.0], 0.25))
    text = (sweep / "report" / "report.md").read_text()
    assert "## Across seeds" in text and "IQM" in text and "performance_profile.png" in text


def test_curves_come_from_the_wandb_files_without_metrics_csv(runs, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(runs / "lander", copy, ignore=shutil.ignore_patterns("report"))
    (copy / "metrics.csv").unlink()
    original, fallback = load_run(runs / "lander"), load_run(copy)
    assert fallback.source == "wandb"
    for column in ("loss/td", "eval/mean_return", "train/epsilon"):
        steps, values = original.curve(column)
        got_steps, got = fallback.curve(column)
        assert got_steps.tolist() == steps.tolist()
        assert got == pytest.approx(values)


def test_a_report_that_fails_midway_leaves_nothing(runs, tmp_path, capsys):
    broken = tmp_path / "broken"
    shutil.copytree(runs / "lander", broken, ignore=shutil.ignore_patterns("report", "wandb"))
    for checkpoint in (broken / "checkpoints").iterdir():  # the delivered one among them
        checkpoint.write_bytes(checkpoint.read_bytes()[:100])  # truncated
    assert cli("report", str(broken)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unreadable" in err[0]
    assert sorted(p.name for p in broken.iterdir()) == sorted(
        p.name for p in (runs / "lander").iterdir() if p.name not in ("report", "wandb")
    )


BAD = [
    # (arguments, words the one error line must contain); {run} is a real run folder
    (["/no/such/run"], ["/no/such/run", "does not exist", "run or sweep folder"]),
    (["{empty}"], ["not a run folder", "config.yaml", "sweep.json"]),
    (["{run}/checkpoints"], ["not a run folder"]),
    (["{run}", "{run}"], ["2 run folders", "out=FOLDER"]),
    (["{run}", "colour=red"], ["colour", "out, episodes"]),
    (["{run}", "episodes=0"], ["episodes", "'0'", ">= 1"]),
    (["{run}", "out={file}"], ["is a file", "folder"]),
    ([], ["needs a run folder", "RUN_DIR"]),
]


@pytest.mark.parametrize(("args", "words"), BAD, ids=[" ".join(a) or "none" for a, _ in BAD])
def test_bad_report_input_is_one_clear_line(args, words, runs, tmp_path, capsys):
    empty, file = tmp_path / "empty", tmp_path / "file.txt"
    empty.mkdir()
    file.write_text("not a folder")
    run = runs / "gridworld_value_iteration"
    shutil.rmtree(run / "report", ignore_errors=True)
    before = sorted(p.name for p in tmp_path.iterdir())
    args = [a.format(run=run, empty=empty, file=file) for a in args]
    assert cli("report", *args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("rlpipe: error: ")
    for word in words:
        assert word in err[0], (word, err[0])
    assert not (run / "report").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert file.read_text() == "not a folder" and not any(empty.iterdir())


def test_real_process_exit_code_and_no_traceback(tmp_path):
    """The console script itself: exit status 2, one line, no traceback, nothing written."""
    result = rlpipe("report", "no_such_run", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0, result.stderr
    assert result.stderr.startswith("rlpipe: error: ") and "no_such_run" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_across_seed_statistics_are_rliables():
    from rlpipe.analysis import seeds

    scores = [100.0, 200.0, 210.0, 220.0, 900.0]
    iqm, low, high = seeds.iqm_interval(scores)
    assert iqm == pytest.approx(trim_mean(scores, 0.25))
    assert min(scores) <= low <= iqm <= high <= max(scores)
    assert seeds.iqm_interval(scores) == (iqm, low, high)  # a fixed bootstrap seed
    p, low, high = seeds.probability_of_improvement([10.0, 11, 12], [1.0, 2, 3])
    assert p == 1.0 and low == 1.0
    p, _, _ = seeds.probability_of_improvement([1.0, 2, 3], [1.0, 2, 3])
    assert p == pytest.approx(0.5)  # ties count half
    thresholds = np.array([0.0, 150.0, 1000.0])
    profiles, intervals = seeds.performance_profile({"a": scores}, thresholds)
    assert profiles["a"].tolist() == [1.0, 0.8, 0.0]
    assert intervals["a"].shape == (2, 3)


def test_across_seed_intervals_ignore_and_keep_the_global_generator():
    """rliable's bootstrap draws from NumPy's global generator: the intervals must not depend on
    its state (the same runs, the same intervals), and a report must not change it."""
    from rlpipe.analysis import seeds

    scores, other = [100.0, 200.0, 210.0, 220.0, 900.0], [150.0, 160.0, 170.0, 300.0, 400.0]
    thresholds = np.array([0.0, 150.0, 250.0, 1000.0])
    results = []
    for state in (1, 2, 3):
        np.random.seed(state)  # noqa: NPY002 - the global generator is what is under test
        before = np.random.get_state()[1].copy()  # noqa: NPY002
        results.append(
            (
                seeds.iqm_interval(scores),
                seeds.probability_of_improvement(scores, other),
                seeds.iqm_intervals(np.array([scores, other]).T),
                seeds.performance_profile({"a": scores}, thresholds)[1]["a"],
            )
        )
        assert (np.random.get_state()[1] == before).all()  # noqa: NPY002 - restored
    first = results[0]
    for later in results[1:]:
        assert later[0] == first[0] and later[1] == first[1]
        for mine, theirs in zip(later[2], first[2], strict=True):
            np.testing.assert_array_equal(mine, theirs)
        np.testing.assert_array_equal(later[3], first[3])
