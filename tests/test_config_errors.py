"""Bad input: one line on stderr naming the key, the value and what is allowed; exit 2; nothing
written."""

from __future__ import annotations

import ast
import dataclasses
import inspect

import pytest

from conftest import cli, rlpipe
from rlpipe.config import schemas

EXP = "experiment=mars_rover_q_learning"
BAD_TRAIN = [
    # (arguments, words the one error line must contain)
    (["experiment=does_not_exist"], ["experiment", "does_not_exist", "mars_rover_q_learning"]),
    (["env=does_not_exist"], ["env", "does_not_exist", "grid_world"]),
    (["algo=does_not_exist"], ["algo", "does_not_exist", "q_learning"]),
    ([EXP, "algo.lr=-0.1"], ["algo.lr", "-0.1", "(0.0, 1.0]"]),
    ([EXP, "algo.gamma=1.5"], ["algo.gamma", "1.5", "(0.0, 1.0]"]),
    ([EXP, "algo.gamma=0"], ["algo.gamma", "0", "(0.0, 1.0]"]),
    ([EXP, "algo.epsilon_end=2"], ["algo.epsilon_end", "2", "[0.0, 1.0]"]),
    ([EXP, "algo.nope=1"], ["algo.nope", "keys of", "gamma"]),
    ([EXP, "+algo.nope=1"], ["algo.nope", "keys of", "gamma"]),
    ([EXP, "nope=1"], ["nope", "keys of", "seed"]),
    ([EXP, "+nope=1"], ["nope", "keys of", "seed"]),
    ([EXP, "seed=abc"], ["seed", "abc", "int"]),
    ([EXP, "algo.lr=fast"], ["algo.lr", "fast", "float"]),
    ([EXP, "env.num_envs=0"], ["env.num_envs", "0", ">= 1"]),
    ([EXP, "env.misstep_prob=2"], ["env.misstep_prob", "2", "[0.0, 1.0]"]),
    ([EXP, "env.start=99"], ["env.start", "99", "1..6"]),
    ([EXP, "env.observation=pixels"], ["env.observation", "pixels", "one_hot"]),
    ([EXP, "collector.total_frames=-5"], ["collector.total_frames", "-5", ">= 1"]),
    ([EXP, "logger.wandb.mode=sometimes"], ["logger.wandb.mode", "sometimes", "offline"]),
    ([EXP, "logger.progress=loud"], ["logger.progress", "loud", "auto"]),
    ([EXP, "algo.lr=="], ["algo.lr==", "override"]),
    ([EXP, "notakeyvalue"], ["notakeyvalue", "key=value"]),
    ([EXP, "env=lunarlander_box2d"], ["env.start", "GymEnvConfig", "mars_rover_q_learning"]),
    ([EXP, "resume=/no/such/run"], ["/no/such/run", "does not exist"]),
]


def test_version_and_unknown_commands(capsys):
    from rlpipe import __version__

    assert cli("--version") == 0
    assert capsys.readouterr().out.strip() == f"rlpipe {__version__}"
    assert cli("fly") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--version" in err[0] and "'fly'" in err[0], err


@pytest.mark.parametrize(("args", "words"), BAD_TRAIN, ids=[" ".join(a) for a, _ in BAD_TRAIN])
def test_bad_train_input_is_one_clear_line(args, words, in_tmp, capsys):
    code = cli("train", *args, f"run_dir={in_tmp / 'run'}")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1, err
    assert err[0].startswith("rlpipe: error: ")
    for word in words:
        assert word in err[0], (word, err[0])
    assert not (in_tmp / "run").exists()
    assert not (in_tmp / "runs").exists()


BAD_EVAL = [
    (["/no/such/run"], ["/no/such/run", "does not exist"]),
    ([], ["run folder"]),
    (["RUN", "episodes=0"], ["episodes", "0", ">= 1"]),
    (["RUN", "episodes=many"], ["episodes", "many", "integer"]),
    (["RUN", "colour=red"], ["colour", "episodes, video, checkpoint"]),
    (["RUN", "checkpoint=newest"], ["checkpoint", "newest", "delivered, latest, best, confirmed"]),
    (["RUN", "checkpoint=123"], ["no 123 checkpoint", "frame count"]),
]


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("run") / "rover"
    assert (
        cli(
            "train",
            "experiment=mars_rover_value_iteration",
            f"run_dir={folder}",
            "logger.wandb.mode=disabled",
        )
        == 0
    )
    return folder


@pytest.mark.parametrize(("args", "words"), BAD_EVAL, ids=[" ".join(a) for a, _ in BAD_EVAL])
def test_bad_eval_input_is_one_clear_line(args, words, finished_run, capsys):
    args = [str(finished_run) if a == "RUN" else a for a in args]
    before = sorted(p.name for p in finished_run.rglob("*"))
    code = cli("eval", *args)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    for word in words:
        assert word in err[0], (word, err[0])
    assert sorted(p.name for p in finished_run.rglob("*")) == before


def test_existing_run_folder_is_not_overwritten(finished_run, capsys):
    summary = (finished_run / "summary.json").read_text()
    assert cli("train", "experiment=mars_rover_value_iteration", f"run_dir={finished_run}") == 2
    assert "already holds files" in capsys.readouterr().err
    assert (finished_run / "summary.json").read_text() == summary


def test_real_process_exit_code_and_no_traceback(tmp_path):
    """The console script itself: exit status 2, one line, no traceback, nothing written."""
    result = rlpipe("train", "experiment=does_not_exist", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert list(tmp_path.iterdir()) == []


def _schema_classes():
    return [
        obj
        for _, obj in inspect.getmembers(schemas, inspect.isclass)
        if dataclasses.is_dataclass(obj) and obj.__module__ == schemas.__name__
    ]


@pytest.mark.parametrize("schema", _schema_classes(), ids=lambda s: s.__name__)
def test_every_config_field_has_a_docstring(schema):
    tree = ast.parse(inspect.getsource(schema))
    body = tree.body[0].body
    documented = {
        node.target.id
        for node, after in zip(body, body[1:])
        if isinstance(node, ast.AnnAssign)
        and isinstance(after, ast.Expr)
        and isinstance(after.value, ast.Constant)
        and isinstance(after.value.value, str)
    }
    missing = [f.name for f in dataclasses.fields(schema) if f.name not in documented]
    assert not missing, f"{schema.__name__} fields without a docstring: {missing}"
