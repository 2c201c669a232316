"""Every file rlpipe reads, corrupted: one real run folder (a tiny mars_rover_dqn, trained once)
and one real tune folder (a one-trial search), each file of them damaged in several ways, and
every verb that reads it run in this process. Each case ends with exit 2 and one line naming
the file; never a traceback."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import pytest
import torch

from conftest import cli
from rlpipe.run import checkpoint

RUN = [
    "experiment=mars_rover_dqn",
    "collector.total_frames=1024",
    "logger.every_frames=256",
    "checkpoint.every_frames=512",
    "eval.every_frames=512",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
    "eval.video_episodes=0",
    "logger.wandb.mode=disabled",
    "logger.progress=never",
]
GARBAGE = bytes(range(256)) * 4


def _half(path: Path) -> bytes:
    return path.read_bytes()[: path.stat().st_size // 2]


def _payload(path: Path, **changed) -> None:
    torch.save({**checkpoint.load(path), **changed}, path)


JSON_DAMAGE = {
    "empty": lambda p: p.write_bytes(b""),
    "truncated": lambda p: p.write_bytes(_half(p)),
    "garbage": lambda p: p.write_bytes(GARBAGE),
    "a list": lambda p: p.write_text("[1, 2]"),
}
DAMAGE = {
    "run.json": {**JSON_DAMAGE, "wrong types": lambda p: p.write_text('{"experiment": 5}')},
    "config.yaml": {
        "empty": lambda p: p.write_bytes(b""),
        "truncated": lambda p: p.write_bytes(_half(p)),
        "garbage": lambda p: p.write_bytes(GARBAGE),
        "a list": lambda p: p.write_text("- env\n- algo\n"),
    },
    "metrics.csv": {
        "truncated mid-row": lambda p: p.write_bytes(_half(p).rsplit(b",", 1)[0] + b",1,2,3,4"),
        "garbage": lambda p: p.write_bytes(GARBAGE),
        "words for steps": lambda p: p.write_text("step,train/episodes\nabc,1\n"),
    },
    "summary.json": {
        **JSON_DAMAGE,
        "wrong types": lambda p: p.write_text('{"eval/mean_return": "high", "train/frames": []}'),
    },
    "checkpoints": {
        "empty": lambda p: p.write_bytes(b""),
        "truncated": lambda p: p.write_bytes(_half(p)),
        "garbage": lambda p: p.write_bytes(GARBAGE),
        "not a dict": lambda p: torch.save([1, 2, 3], p),
        "format 2": lambda p: _payload(p, format=2),
        "wrong types": lambda p: _payload(p, run=[1], frames="many"),
        "no actor": lambda p: _payload(p, modules={}),
        "a run state without counters": lambda p: _payload(p, run={"recent": []}),
    },
}
VERBS = {
    "eval": lambda run: ["eval", str(run)],
    "export": lambda run: ["export", str(run), "format=torchscript"],
    "record": lambda run: ["record", str(run)],
    "report": lambda run: ["report", str(run), "episodes=2"],
    "train resume=": lambda run: ["train", f"resume={run}"],
}
READS = {
    "run.json": list(VERBS),
    "config.yaml": list(VERBS),
    "metrics.csv": ["report", "train resume="],
    "summary.json": ["report"],
    "checkpoints": ["eval", "export", "record", "train resume="],
}
"""Which verbs read each file (a checkpoint: the delivered one, or the newest for a resume; the
report of a DQN run on a finite world reads its Q-table from summary.json, not a checkpoint)."""
INSIDE = {"no actor": ["eval", "export", "train resume="], "a run state without counters": [
    "train resume="]}  # fmt: skip
"""Damage inside a checkpoint that loads: found by the verbs that use that part of it (record
refuses the Mars rover, which MuJoCo does not draw, before it builds the policy)."""
CASES = [(name, how) for name, ways in DAMAGE.items() for how in ways]


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("corruption")
    assert cli("train", *RUN, f"run_dir={root / 'run'}") == 0
    return root / "run"


def _damage(run: Path, name: str, how: str) -> list[Path]:
    """Damage the file ``name`` of ``run`` (every checkpoint, for "checkpoints")."""
    if name == "checkpoints":
        paths = [p for kind in checkpoint.KINDS for p in checkpoint.list_checkpoints(
            run / "checkpoints", kind)]  # fmt: skip
    else:
        paths = [run / name]
    for path in paths:
        DAMAGE[name][how](path)
    return paths


@pytest.mark.parametrize(("name", "how"), CASES, ids=[f"{n}-{h}" for n, h in CASES])
def test_a_damaged_file_is_one_line_naming_it(name, how, finished, tmp_path, capsys):
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    damaged = _damage(run, name, how)
    before = _contents(run)
    for verb in INSIDE.get(how, READS[name]):
        code = cli(*VERBS[verb](run))
        err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
        assert code == 2, (verb, code, err)
        assert len(err) == 1 and err[0].startswith("rlpipe: error:"), (verb, err)
        assert any(path.name in err[0] for path in damaged), (verb, err)
        assert _contents(run) == before, verb  # nothing written, nothing removed


def _contents(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_the_undamaged_folder_works_with_every_verb(finished, tmp_path, capsys):
    """What the cases above damage: a folder every verb reads (record refuses the Mars rover,
    which MuJoCo does not draw, after reading it)."""
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    assert cli(*VERBS["eval"](run)) == 0
    assert cli(*VERBS["report"](run)) == 0
    assert cli(*VERBS["export"](run)) == 0
    assert cli(*VERBS["record"](run)) == 2
    assert "needs a MuJoCo env" in capsys.readouterr().err
    assert cli("train", f"resume={run}", "collector.total_frames=1280") == 0


SEARCH = [
    "experiment=gridworld_q_learning",
    "collector.total_frames=1000",
    "eval.every_frames=500",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "logger.wandb.mode=disabled",
    "logger.progress=never",
    "tune.trials=1",
]
STUDY_DAMAGE = {
    "empty": lambda p: p.write_bytes(b""),
    "truncated": lambda p: p.write_bytes(_half(p)),
    "garbage": lambda p: p.write_bytes(GARBAGE),
}


@pytest.fixture(scope="module")
def searched(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("search")
    (root / "space.yaml").write_text("algo.lr: {low: 0.01, high: 0.5}\n")
    space = f"tune.space={root / 'space.yaml'}"
    assert cli("tune", *SEARCH, space, f"run_dir={root / 'search'}") == 0
    return root / "search"


@pytest.mark.parametrize("how", list(STUDY_DAMAGE))
def test_a_damaged_study_is_one_line_naming_it(how, searched, tmp_path, capsys):
    root = tmp_path / "search"
    shutil.copytree(searched, root)
    STUDY_DAMAGE[how](root / "study.db")
    before = _contents(root)
    assert cli("tune", f"resume={root}") == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and "study.db" in err[0], err
    assert _contents(root) == before
