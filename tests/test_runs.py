"""The run folder contract, W&B offline files read back with wandb's own reader, resume,
`rlpipe eval`, and same seed -> same metrics.csv."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import cli
from rlpipe.run import checkpoint


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def _wandb_records(run_dir: Path) -> list[dict]:
    """Every record of the offline run, decoded by wandb's own transaction-log reader."""
    (offline,) = (run_dir / "wandb").glob("offline-run-*")
    exe = Path(sys.executable).with_name("wandb")
    out = subprocess.run(
        [str(exe), "leet", "inspect", "--json", str(offline)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    return [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]


@pytest.fixture(scope="module")
def learner_run(tmp_path_factory):
    """A Q-learning run with its W&B offline files, trained in this process from the folder
    above it (as `rlpipe train` from a shell there); its stdout kept in train.stdout."""
    folder = tmp_path_factory.mktemp("runs") / "rover"
    out = io.StringIO()
    with contextlib.chdir(folder.parent), contextlib.redirect_stdout(out):
        code = cli(
            "train",
            "experiment=mars_rover_q_learning",
            f"run_dir={folder}",
            "collector.total_frames=3000",
            "checkpoint.every_frames=1000",
            "logger.every_frames=500",
            "eval.every_frames=1000",
            "logger.wandb.tags=[test,rover]",
        )
    assert code == 0, out.getvalue()[-2000:]
    (folder.parent / "train.stdout").write_text(out.getvalue())
    return folder


def test_the_closing_lines_print_commands_that_run_as_printed(learner_run):
    """`rlpipe train`'s "next:" commands run as printed in the shell it ran in (the console
    script's path where rlpipe is not on PATH, as with `make train`)."""
    out = (learner_run.parent / "train.stdout").read_text()
    (line,) = [line for line in out.splitlines() if line.startswith("  next: ")]
    evaluate = next(c for c in line.removeprefix("  next: ").split("   ") if " eval " in c)
    before = set((learner_run / "eval").glob("*")) if (learner_run / "eval").exists() else set()
    done = subprocess.run(
        shlex.split(evaluate), cwd=learner_run.parent, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, (evaluate, done.stderr[-2000:])
    for made in set((learner_run / "eval").glob("*")) - before:  # the module's other tests
        made.unlink()


def test_run_folder_holds_the_contract(learner_run):
    for name in ("config.yaml", "run.json", "metrics.csv", "summary.json", "checkpoints", "wandb"):
        assert (learner_run / name).exists(), name
    config = yaml.safe_load((learner_run / "config.yaml").read_text())
    assert config["algo"]["name"] == "q_learning" and config["collector"]["total_frames"] == 3000
    rows = _rows(learner_run / "metrics.csv")
    steps = [int(r["step"]) for r in rows]
    assert steps == sorted(set(steps)) and steps[-1] == 3000
    assert {"train/epsilon", "train/q_max_error", "eval/mean_return"} <= set(rows[0])
    summary = json.loads((learner_run / "summary.json").read_text())
    for key in (
        "eval/mean_return",
        "eval/std_return",
        "eval/episodes",
        "time/total_s",
        "time/train_s",
        "train/frames",
        "result/Q",
        "result/policy",
    ):
        assert key in summary, key
    assert summary["train/frames"] == 3000
    assert 0 < summary["time/train_s"] < summary["time/total_s"]  # evaluations left out
    assert summary["eval/mean_return"] == pytest.approx(100.0)  # greedy: left to state 1
    assert checkpoint.latest(learner_run / "checkpoints").name == "step_000000003000.pt"


def test_wandb_offline_run_holds_config_and_metrics(learner_run):
    records = _wandb_records(learner_run)
    run = next(r["run"] for r in records if r["type"] == "run")
    config = run["config"]["update"]
    assert config["algo"]["name"] == "q_learning"
    assert config["collector"]["total_frames"] == 3000
    meta = json.loads((learner_run / "run.json").read_text())
    assert run["run_id"] == meta["wandb_id"]
    history = [r["history"] for r in records if r["type"] == "history"]
    logged = {int(h["step"]["num"]): h["item"] for h in history}
    rows = {int(r["step"]): r for r in _rows(learner_run / "metrics.csv")}
    assert set(logged) == set(rows)
    for step, item in logged.items():
        for key, value in rows[step].items():
            if key != "step" and value != "":
                assert float(item[key]) == pytest.approx(float(value)), (step, key)


def test_eval_reads_the_delivered_checkpoint_or_the_one_named(learner_run, capsys):
    summary = json.loads((learner_run / "summary.json").read_text())
    assert cli("eval", str(learner_run)) == 0  # the test episodes of the delivered policy
    out = capsys.readouterr().out
    assert "eval/mean_return" in out and "eval/episodes" in out
    (saved,) = (learner_run / "eval").glob("eval-*.json")
    result = json.loads(saved.read_text())
    assert result["checkpoint/frames"] == summary["delivered/frames"]
    assert result["checkpoint/kind"] == summary["delivered/kind"] != "step"
    for key in ("eval/episodes", "eval/mean_return", "eval/success_rate", "eval/std_return"):
        if key in summary:  # the same test episodes, the same policy: the same figures
            assert result[key] == summary[key], key
    saved.unlink()
    assert cli("eval", str(learner_run), "episodes=7", "checkpoint=latest") == 0
    (saved,) = (learner_run / "eval").glob("eval-*.json")
    result = json.loads(saved.read_text())
    assert result["eval/episodes"] == 7 and result["checkpoint/frames"] == 3000
    assert result["checkpoint/kind"] == "step"
    saved.unlink()


def test_resume_continues_from_the_checkpoint(tmp_path):
    folder = tmp_path / "run"
    common = [
        "experiment=mars_rover_q_learning",
        "logger.wandb.mode=disabled",
        "checkpoint.every_frames=1000",
        "logger.every_frames=500",
    ]
    assert cli("train", *common, f"run_dir={folder}", "collector.total_frames=2000") == 0
    assert cli("train", f"resume={folder}", "collector.total_frames=4000") == 0
    steps = [int(r["step"]) for r in _rows(folder / "metrics.csv")]
    assert steps == sorted(set(steps)) and steps[0] < 2000 and steps[-1] == 4000
    assert json.loads((folder / "summary.json").read_text())["train/frames"] == 4000


def _deterministic_columns(path: Path) -> list[dict]:
    """metrics.csv without wall-clock columns (time/*), which no seed can fix."""
    return [{k: v for k, v in row.items() if not k.startswith("time/")} for row in _rows(path)]


@pytest.mark.parametrize("experiment", ["mars_rover_misstep_q_learning", "gridworld_td0"])
def test_same_seed_same_metrics_other_seed_different(experiment, tmp_path):
    def run(name, seed):
        assert (
            cli(
                "train",
                f"experiment={experiment}",
                f"run_dir={tmp_path / name}",
                f"seed={seed}",
                "collector.total_frames=4000",
                "logger.every_frames=500",
                "logger.wandb.mode=disabled",
            )
            == 0
        )
        return _deterministic_columns(tmp_path / name / "metrics.csv")

    first, again, other = run("a", 0), run("b", 0), run("c", 1)
    assert first == again
    assert first != other


def test_final_evaluation_never_overwrites_the_one_logged_at_its_step(tmp_path):
    """The last evaluation during training and the final one fall on the same step: metrics.csv
    keeps both (eval/* and final/*), summary.json carries the final one, and the report's
    evaluation curve keeps the one made during training at that step."""
    from conftest import SCALED_RUN
    from rlpipe.run.reading import load_run

    folder = tmp_path / "run"
    assert cli("train", *SCALED_RUN, "collector.total_frames=512", f"run_dir={folder}") == 0
    with open(folder / "metrics.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    last = rows[-1]
    assert int(last["step"]) == 512
    assert last["eval/mean_return"] and last["final/mean_return"]  # both, in one row
    summary = json.loads((folder / "summary.json").read_text())
    assert float(last["final/mean_return"]) == pytest.approx(summary["eval/mean_return"])
    steps, returns = load_run(folder).curve("eval/mean_return")
    assert list(steps) == [256, 512]
    assert returns[-1] == pytest.approx(float(last["eval/mean_return"]))
