"""Bad input beyond the config table of test_config_errors.py: more configs, broken run folders
and checkpoints (one line, exit 2, the folder untouched), invalid actions for every env and
malformed FiniteMDP arrays (one-line ValueError naming what is allowed).
"""

from __future__ import annotations

import hashlib
import io
import shutil
from contextlib import redirect_stderr
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from conftest import cli, rlpipe
from rlpipe.envs import FiniteMDP, LanderEnv, MarsRover
from rlpipe.run import checkpoint

DQN = "experiment=mars_rover_dqn"
BAD_CONFIG = [
    # (arguments, words the one error line must contain)
    ([DQN, "algo.buffer_size=10"], ["algo.buffer_size", "10", ">= algo.batch_size (64)"]),
    ([DQN, "algo.lr=-1"], ["algo.lr", "-1", "> 0.0"]),
    ([DQN, "algo.gamma=-0.5"], ["algo.gamma", "-0.5", "(0.0, 1.0]"]),
    ([DQN, "algo.epsilon_start=1.5"], ["algo.epsilon_start", "1.5", "[0.0, 1.0]"]),
    ([DQN, "algo.epsilon_end=-0.1"], ["algo.epsilon_end", "-0.1", "[0.0, 1.0]"]),
    ([DQN, "algo.hidden=abc"], ["algo.hidden", "abc", "list"]),
    ([DQN, "algo.hidden=[32,0]"], ["algo.hidden", "[32, 0]", ">= 1"]),
    ([DQN, "env.num_envs=0"], ["env.num_envs", "0", ">= 1"]),
    ([DQN, "eval.goal_fraction=0.5"], ["eval.goal_fraction", "0.5", "null unless"]),
    (["experiment=lander_dqn", "env.num_envs=0"], ["env.num_envs", "0", ">= 1"]),
    (["experiment=lander_dqn", "env.task=fly"], ["env.task", "fly", "land"]),
    (["experiment=lander_dqn", "+env.options.gravity=abc"], ["env.options", "gravity"]),
    (["experiment=cartpole_reinforce", "env.id=NoSuchEnv-v0"], ["env.id", "NoSuchEnv-v0", "id"]),
    (
        ["experiment=lander_ppo", "algo.minibatch_size=100000", "collector.total_frames=600"],
        ["algo.minibatch_size", "100000", "frames_per_batch"],
    ),
    (["experiment=walker_reinforce", "env.start=42"], ["env.start", "42", "allowed"]),
    # parallel Q-learning
    (
        ["experiment=lander_pqn", "collector.frames_per_batch=1000"],
        ["collector.frames_per_batch", "1000", "a multiple of env.num_envs (128)"],
    ),
    (
        ["experiment=lander_pqn", "algo.minibatch_size=100000"],
        ["algo.minibatch_size", "100000", "at most collector.frames_per_batch (4096)"],
    ),
    (
        ["experiment=lander_pqn", "algo.epsilon_start=0.1", "algo.epsilon_end=0.5"],
        ["algo.epsilon_end", "0.5", "at most algo.epsilon_start (0.1)"],
    ),
    (["experiment=lander_pqn", "algo.optimizer=sgd"], ["algo.optimizer", "sgd", "radam, adam"]),
    (["experiment=lander_pqn", "algo.q_lambda=1.5"], ["algo.q_lambda", "1.5", "[0.0, 1.0]"]),
    (["experiment=lander_pqn", "algo.epochs=0"], ["algo.epochs", "0", ">= 1"]),
    (["experiment=lander_pqn", "algo.tau=0.1"], ["algo.tau='0.1' is not a known key"]),
    (["experiment=lander_pqn", "env.continuous=true"], ["env.continuous", "discrete actions"]),
    (["experiment=lander_pqn", "collector.workers=2"], ["collector.workers", "algo dqn only"]),
    (["experiment=lander_pqn", "device=auto"], ["device", "cpu for algo pqn"]),
    ([DQN, "device=tpu"], ["device", "tpu", "cpu, cuda, auto"]),
    (["experiment=walker_reinforce", "device=auto"], ["device", "cpu for algo reinforce"]),
    # the MuJoCo walker
    (["experiment=walker_mujoco_ppo", "env.observation=pixels"], ["env.observation", "joints"]),
    (["experiment=walker_mujoco_ppo", "env.model_frames=0"], ["env.model_frames", ">= 1"]),
    (["experiment=walker_mujoco_ppo", "env.max_steps=0"], ["env.max_steps", ">= 1"]),
    (
        ["experiment=walker_mujoco_ppo", "+env.options.start_state=5"],
        ["env.options", "start_state", "a leg down"],
    ),
    (["experiment=walker_mujoco_ppo", "+env.options.bogus=1"], ["env.options", "vary_physics"]),
    (
        ["experiment=walker_mujoco_policy_iteration", "env.continuous=true"],
        ["env.continuous", "4 actions", "policy_iteration"],
    ),
    (
        ["experiment=walker_mujoco_reinforce", "env.continuous=true"],
        ["env.continuous", "eval.goal_fraction"],
    ),
    (["experiment=walker_mujoco_ppo", "eval.goal_fraction=0.9"], ["eval.goal_fraction", "walker"]),
    (
        ["experiment=walker_mujoco_policy_iteration", "algo=q_learning"],
        ["env", "walker", "does not fit"],
    ),
    # list- and dict-valued keys
    ([DQN, "algo.hidden=[]"], ["algo.hidden", "[]", "non-empty list of integers"]),
    ([DQN, "algo.hidden=[[64,64]]"], ["algo.hidden", "[[64, 64]]", "list of integers"]),
    ([DQN, "algo.hidden=[-8]"], ["algo.hidden", "[-8]", ">= 1"]),
    ([DQN, "algo.hidden=[true]"], ["algo.hidden", "True", "Integer"]),
    (["experiment=walker_reinforce", "algo.hidden=[]"], ["algo.hidden", "non-empty"]),
    (["experiment=lander_ppo", "algo.hidden=[0,64]"], ["algo.hidden", "[0, 64]", ">= 1"]),
    ([DQN, "logger.wandb.tags=[[a]]"], ["logger.wandb.tags", "list of strings"]),
    (["experiment=lander_dqn", "env.options.gravity=-5"], ["+env.options.gravity", "adds"]),
    (["experiment=lander_dqn", "env.gravity=1e9"], ["env.gravity='1e9' is not a known key"]),
    (["experiment=lander_dqn", "env.options=[1]"], ["env.options", "a mapping"]),
    (["experiment=lander_dqn", "+env.options.bogus=1"], ["env.options", "bogus", "gravity"]),
    (["experiment=lander_dqn", "+env.options.gravity=[1]"], ["gravity", "expected a number"]),
    (["experiment=lander_dqn", "env.continuous=true"], ["env.continuous", "discrete actions"]),
    (["experiment=lunarlander_box2d_dqn", "+env.kwargs.bogus=1"], ["env.kwargs", "bogus"]),
    (["experiment=lunarlander_box2d_dqn", "env.kwargs=[1]"], ["env.kwargs", "a mapping"]),
    (
        ["experiment=lunarlander_box2d_dqn", "+env.kwargs.continuous=true"],
        ["env.id", "LunarLander-v3", "discrete actions"],
    ),
]


@pytest.mark.parametrize(("args", "words"), BAD_CONFIG, ids=[" ".join(a) for a, _ in BAD_CONFIG])
def test_bad_config_is_one_clear_line(args, words, in_tmp, capsys):
    code = cli("train", *args, f"run_dir={in_tmp / 'run'}", "logger.wandb.mode=disabled")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("rlpipe: error: ")
    for word in words:
        assert word in err[0], (word, err[0])
    assert not (in_tmp / "run").exists() and not (in_tmp / "runs").exists()


def test_run_dir_below_a_regular_file(in_tmp, capsys):
    """A run folder that cannot be created (its parent is a file: refused as root too)."""
    (in_tmp / "file").write_text("not a folder")
    code = cli("train", "experiment=mars_rover_value_iteration", f"run_dir={in_tmp}/file/run")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "cannot be created" in err[0], err
    assert (in_tmp / "file").read_text() == "not a folder"


# ---------------------------------------------------------------- broken run folders
@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """Two finished runs (DQN and Q-learning on the Mars rover), W&B off."""
    root = tmp_path_factory.mktemp("finished")
    for name, experiment in (("dqn", DQN), ("q", "experiment=mars_rover_q_learning")):
        code = cli(
            "train",
            experiment,
            f"run_dir={root / name}",
            "collector.total_frames=1024",
            "checkpoint.every_frames=512",
            "eval.episodes=3",
            "eval.test_episodes=3",
            "eval.confirm_episodes=3",
            "eval.num_envs=3",
            "logger.wandb.mode=disabled",
        )
        assert code == 0
    return root


def _truncate_latest(run: Path) -> None:
    """The newest checkpoint (what resume reads) and the delivered one (what eval reads)."""
    for path in {checkpoint.latest(run / "checkpoints"), checkpoint.delivered(run / "checkpoints")}:
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _foreign_checkpoint(run: Path, other: Path) -> None:
    shutil.copy(checkpoint.latest(other / "checkpoints"), run / "checkpoints" / "step_9999999.pt")


def _not_a_checkpoint(run: Path, other: Path) -> None:
    torch.save([1, 2, 3], run / "checkpoints" / "step_9999999.pt")


BROKEN = [
    # (what is done to a copy of the DQN run, extra resume overrides, words of the error line)
    ("run.json removed", lambda r, o: (r / "run.json").unlink(), [], ["has no run.json"]),
    ("config.yaml removed", lambda r, o: (r / "config.yaml").unlink(), [], ["has no config.yaml"]),
    ("run.json corrupt", lambda r, o: (r / "run.json").write_text("{oops"), [], ["corrupt"]),
    ("checkpoint truncated", lambda r, o: _truncate_latest(r), [], ["unreadable", "complete"]),
    ("checkpoint of another experiment", _foreign_checkpoint, [], ["belongs to experiment"]),
    ("file that is no checkpoint", _not_a_checkpoint, [], ["not an rlpipe checkpoint"]),
    ("other network sizes", lambda r, o: None, ["algo.hidden=[8]"], ["does not fit", "size"]),
    ("other observation shape", lambda r, o: None, ["env.observation=index"], ["does not fit"]),
]


def _contents(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.mark.parametrize(("name", "damage", "extra", "words"), BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_run_folder_is_refused_untouched(name, damage, extra, words, finished, tmp_path):
    run = tmp_path / "dqn"
    shutil.copytree(finished / "dqn", run)
    damage(run, finished / "q")
    before = _contents(run)
    evals = [["eval", str(run), "checkpoint=latest"]] + (
        [["eval", str(run)]] if "trunc" in name else []
    )
    commands = [["train", f"resume={run}", *extra]] + ([] if extra else evals)
    for command in commands:
        buffer = io.StringIO()
        with redirect_stderr(buffer):
            code = cli(*command)
        err = buffer.getvalue().strip().splitlines()
        assert code == 2 and len(err) == 1, (command, err)
        for word in words:
            assert word in err[0], (word, err[0])
        assert _contents(run) == before, command


DAMAGED_FILES = [
    # (file, what it is made to hold, words of the error line)
    ("summary.json", "{oops", ["summary.json is corrupt", "not valid JSON"]),
    ("summary.json", "[1, 2]", ["summary.json is corrupt", "a JSON list"]),
    ("summary.json", b"\xff\xfe\x00garbage", ["summary.json is corrupt"]),
    ("metrics.csv", "hello,world\n1,2\n", ["metrics.csv is corrupt", "no step column"]),
    ("metrics.csv", "step,train/loss\nabc,1\n", ["metrics.csv is corrupt", "not a number"]),
    ("metrics.csv", b"\xff\xfe\x00garbage", ["metrics.csv is corrupt"]),
]


@pytest.mark.parametrize(
    ("name", "content", "words"), DAMAGED_FILES, ids=[f"{n} {c!r}" for n, c, _ in DAMAGED_FILES]
)
def test_report_of_a_damaged_file_is_one_line_naming_it(name, content, words, finished, tmp_path):
    run = tmp_path / "dqn"
    shutil.copytree(finished / "dqn", run)
    path = run / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    buffer = io.StringIO()
    with redirect_stderr(buffer):
        code = cli("report", str(run))
    err = buffer.getvalue().strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert str(run) in err[0] and all(word in err[0] for word in words), err[0]
    assert not (run / "report").exists()


def test_run_dir_that_is_a_file_is_one_line(in_tmp, capsys):
    (in_tmp / "file").write_text("not a folder")
    code = cli("train", "experiment=mars_rover_value_iteration", f"run_dir={in_tmp}/file")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "is a file, not a folder" in err[0], err
    assert (in_tmp / "file").read_text() == "not a folder"


def test_truncated_checkpoint_in_a_real_process(finished, tmp_path):
    """The console script itself: exit 2, one line, no traceback, for a damaged checkpoint."""
    run = tmp_path / "dqn"
    shutil.copytree(finished / "dqn", run)
    _truncate_latest(run)
    result = rlpipe("train", f"resume={run}", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0, result.stderr
    assert "unreadable" in result.stderr and "Traceback" not in result.stderr


# ---------------------------------------------------------------- invalid actions
NAN = float("nan")


def _finite_torchrl(action):
    env = MarsRover().torchrl_env(3, seed=0)
    env.step(env.reset().set("action", action))


def _finite_gym(action):
    env = gym.make("rlpipe/MarsRover-v0").unwrapped
    env.reset(seed=0)
    env.step(action)


def _lander(action, continuous=False):
    env = LanderEnv(3, seed=0, continuous=continuous)
    try:
        env.step(env.reset().set("action", action))
    finally:
        env.close()


def _lander_gym(action, env_id="rlpipe/Lander-v0"):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    try:
        env.step(action)
    finally:
        env.close()


BAD_ACTIONS = [
    # (id, call, words of the one-line ValueError)
    ("finite out of range", lambda: _finite_torchrl(torch.tensor([0, 5, 1])), ["[0, 2)"]),
    ("finite negative", lambda: _finite_torchrl(torch.tensor([-1, 0, 0])), ["[0, 2)"]),
    ("finite wrong shape", lambda: _finite_torchrl(torch.zeros(3, 2, dtype=torch.long)), ["(3,)"]),
    ("finite fraction", lambda: _finite_torchrl(torch.tensor([0.5, 1.0, 0.0])), ["integers"]),
    ("finite NaN", lambda: _finite_torchrl(torch.tensor([NAN, 1.0, 0.0])), ["integers"]),
    ("finite gym out of range", lambda: _finite_gym(7), ["[0, 2)"]),
    ("finite gym wrong shape", lambda: _finite_gym([0, 1]), ["shape (1,)"]),
    ("finite gym NaN", lambda: _finite_gym(NAN), ["integers"]),
    ("lander out of range", lambda: _lander(torch.tensor([0, 4, 1])), ["0..3"]),
    ("lander negative", lambda: _lander(torch.tensor([0, -1, 1])), ["0..3"]),
    ("lander float dtype", lambda: _lander(torch.tensor([0.0, 1.0, 1.0])), ["integer", "(3,)"]),
    ("lander NaN", lambda: _lander(torch.tensor([NAN, 1.0, 1.0])), ["integer"]),
    ("continuous NaN", lambda: _lander(torch.tensor([[0, NAN]] * 3), True), ["[-1, 1]"]),
    ("continuous inf", lambda: _lander(torch.tensor([[0, np.inf]] * 3), True), ["[-1, 1]"]),
    ("continuous out of range", lambda: _lander(torch.tensor([[0, 2.0]] * 3), True), ["[-1, 1]"]),
    ("continuous wrong shape", lambda: _lander(torch.zeros(3, 3), True), ["shape (3, 2)"]),
    ("continuous int dtype", lambda: _lander(torch.zeros(3, 2, dtype=torch.long), True), ["float"]),
    ("lander gym out of range", lambda: _lander_gym(4), ["0..3"]),
    ("lander gym NaN", lambda: _lander_gym(np.float32(NAN)), ["integer"]),
    ("lander gym wrong shape", lambda: _lander_gym([0, 1]), ["shape (1,)"]),
    (
        "lander gym continuous NaN",
        lambda: _lander_gym(np.array([0, NAN], np.float32), "rlpipe/LanderContinuous-v0"),
        ["[-1, 1]"],
    ),
]


@pytest.mark.parametrize(("name", "call", "words"), BAD_ACTIONS, ids=[b[0] for b in BAD_ACTIONS])
def test_invalid_action_is_one_clear_value_error(name, call, words):
    with pytest.raises(ValueError) as caught:
        call()
    message = str(caught.value)
    assert "\n" not in message
    for word in words:
        assert word in message, (word, message)


# ---------------------------------------------------------------- malformed FiniteMDP arrays
P2 = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [1.0, 0.0]]])  # 2 states, 2 actions
R2 = np.zeros((2, 2))
BAD_MDPS = [
    # (id, keyword arguments, words of the one-line ValueError)
    ("P not 3-d", {"P": np.ones((2, 2)), "R": R2}, ["P has shape", "[S, A, S]"]),
    ("P not square", {"P": np.ones((2, 2, 3)) / 3, "R": R2}, ["[S, A, S]"]),
    ("P negative", {"P": P2 * -1, "R": R2}, ["probabilities >= 0"]),
    ("P rows", {"P": P2 * 0.5, "R": R2}, ["sums to 0.5", "sum to 1"]),
    ("P not numeric", {"P": [["a"]], "R": R2}, ["P is not numeric"]),
    ("P NaN", {"P": P2 * np.nan, "R": R2}, ["P holds NaN"]),
    ("R shape", {"P": P2, "R": np.zeros(3)}, ["R has shape", "(2, 2, 2) or (2, 2)"]),
    ("R inf", {"P": P2, "R": R2 + np.inf}, ["R holds NaN or inf"]),
    ("terminal dtype", {"P": P2, "R": R2, "terminal": [0, 1]}, ["terminal", "bool [2]"]),
    ("mask shape", {"P": P2, "R": R2, "action_mask": np.ones(2, bool)}, ["bool (2, 2)"]),
    (
        "mask row empty",
        {"P": P2, "R": R2, "action_mask": np.array([[True, True], [False, False]])},
        ["allows no action"],
    ),
    ("start out of range", {"P": P2, "R": R2, "start": 5}, ["state index in [0, 2)"]),
    ("start not a distribution", {"P": P2, "R": R2, "start": [0.3, 0.3]}, ["distribution"]),
    ("all terminal", {"P": P2, "R": R2, "terminal": np.ones(2, bool)}, ["explicit start"]),
]


@pytest.mark.parametrize(("name", "kwargs", "words"), BAD_MDPS, ids=[b[0] for b in BAD_MDPS])
def test_malformed_finite_mdp_is_one_clear_value_error(name, kwargs, words):
    with pytest.raises(ValueError) as caught:
        FiniteMDP(**kwargs)
    message = str(caught.value)
    assert "\n" not in message
    for word in words:
        assert word in message, (word, message)


@pytest.mark.skipif(torch.cuda.is_available(), reason="a GPU is here")
def test_cuda_asked_for_without_a_gpu_is_one_line(in_tmp, capsys):
    code = cli("train", DQN, "device=cuda", f"run_dir={in_tmp / 'run'}")
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "no GPU" in err[0], err
    assert not (in_tmp / "run").exists()


def _damages(text: bytes) -> dict[str, bytes]:
    """The ways a file gets damaged: emptied, cut in half, overwritten with garbage bytes."""
    return {"empty": b"", "truncated": text[: len(text) // 2], "garbage": b"\xff\xfe\x00\x9c" * 64}


WRONG_TYPES = {
    "config.yaml": b"- just\n- a list\n",
    "run.json": b'{"experiment": 5, "overrides": "x", "choices": []}',
    "summary.json": b'{"eval/mean_return": "high"}',
    "metrics.csv": b"step,eval/mean_return\n1,2,3,4\n",
}
VERBS = {
    "eval": lambda run: ("eval", str(run), "episodes=2", "video=0"),
    "report": lambda run: ("report", str(run)),
    "export": lambda run: ("export", str(run), "format=torchscript"),
    "record": lambda run: ("record", str(run), "episodes=1"),
    "resume": lambda run: ("train", f"resume={run}", "collector.total_frames=1536"),
}


def test_every_verb_on_every_damaged_file_is_one_line_or_a_result(finished, tmp_path):
    """The corruption matrix: each file a run folder holds, damaged each way, under each verb
    that reads the folder: exit 2 with one line (no traceback), or exit 0."""
    pristine = finished / "dqn"
    files = ["config.yaml", "run.json", "metrics.csv", "summary.json"]
    failures = []
    for name in [*files, "checkpoint"]:
        if name == "checkpoint":
            target = checkpoint.latest(pristine / "checkpoints")
            damages = _damages(target.read_bytes())
        else:
            damages = _damages((pristine / name).read_bytes()) | {"wrong types": WRONG_TYPES[name]}
        for damage, content in damages.items():
            for verb, args in VERBS.items():
                run = tmp_path / f"{name}-{damage}-{verb}".replace(" ", "_")
                shutil.copytree(pristine, run)
                if name == "checkpoint":
                    for path in (run / "checkpoints").iterdir():
                        path.write_bytes(content)
                else:
                    (run / name).write_bytes(content)
                err = io.StringIO()
                try:
                    with redirect_stderr(err):
                        code = cli(*args(run))
                except BaseException as exc:  # noqa: BLE001 - a traceback is what this looks for
                    failures.append(f"{name} {damage} {verb}: raised {exc!r:.200}")
                    continue
                lines = err.getvalue().strip().splitlines()
                if code == 0 or (code == 2 and len(lines) == 1 and "Traceback" not in lines[0]):
                    continue
                failures.append(f"{name} {damage} {verb}: exit {code}, stderr {lines[-3:]}")
    assert not failures, "\n".join(failures)
