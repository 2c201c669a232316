"""Every experiment preset runs end to end with tiny overrides, and every config key of every
schema the presets use is read by something."""

from __future__ import annotations

import dataclasses
import functools
import json
from pathlib import Path

import pytest
from filelock import FileLock

from conftest import cli
from rlpipe.config import compose_run, options, tracking_reads, untracked
from rlpipe.run.video import renderer_problem

TINY = [
    "collector.total_frames=600",
    "logger.every_frames=200",
    "eval.every_frames=300",
    "checkpoint.every_frames=300",
    "eval.episodes=3",
    "eval.test_episodes=3",
    "eval.confirm_episodes=3",
    "eval.num_envs=3",
    "logger.wandb.mode=disabled",
]
COMPILED = "lander_dqn"
"""The one preset run as it compiles (torch.compile's warm-up, tens of seconds); every other
preset that compiles runs eager here."""
MODEL_FRAMES = 1600
"""Frames a walker run estimates its model from (the presets' 12,800 take ~10 s)."""
BATCH_FRAMES, EPOCHS = 512, 2
"""At most, a batch's frames and PPO's epochs over it (lander_ppo's 8192 x 10 take ~5 s)."""
VIDEOS = {"lander_dqn", "walker_mujoco_policy_iteration"}
"""The presets run as they record their final evaluation's video (MuJoCo's off-screen renderer
and ffmpeg: seconds a run), one per path that records (rlpipe.run.protocol for the learners,
rlpipe.tabular.runs for the tabular runs) and per rendering world; every other run records
none (eval.video_episodes is read all the same)."""


@functools.cache
def _preset(name: str):
    with untracked():
        return compose_run([f"experiment={name}"]).cfg


def tiny(name: str, video: bool = False) -> list[str]:
    """TINY, and the preset's own costs cut where its config has them; no video unless
    ``video``."""
    cfg = _preset(name)
    extra = [] if video else ["eval.video_episodes=0"]
    if getattr(cfg.algo, "compile", False) and name != COMPILED:
        extra.append("algo.compile=false")
    if getattr(cfg.env, "model_frames", 0) > MODEL_FRAMES:
        extra.append(f"env.model_frames={MODEL_FRAMES}")
    if cfg.collector.frames_per_batch > BATCH_FRAMES and getattr(cfg.algo, "epochs", 0):
        extra.append(f"collector.frames_per_batch={BATCH_FRAMES}")
        extra.append(f"algo.minibatch_size={min(cfg.algo.minibatch_size, BATCH_FRAMES // 4)}")
        extra.append(f"algo.epochs={min(cfg.algo.epochs, EPOCHS)}")
    return [*TINY, *extra]


VARIANTS = [(name, []) for name in options("experiment")] + [
    # paths the presets leave untouched, so that every key is exercised
    (
        "mars_rover_value_iteration",
        ["logger.wandb.mode=offline", "logger.wandb.entity=null", "logger.progress=always"],
    ),
    ("mars_rover_q_learning", ["eval.goal_return=50", "eval.stop_at_goal=true"]),
    ("gridworld_sarsa_lambda", ["algo.trace=replacing"]),
    ("gridworld_policy_evaluation", ["algo.method=exact", "algo.policy=optimal"]),
    ("gridworld_td0", ["algo.policy=optimal"]),
    (
        "mars_rover_dqn",
        [
            "algo.prioritized=true",
            "algo.target_update=hard",
            "algo.optimizer=adamw",
            "algo.n_step=3",
            "algo.dueling=true",
        ],
    ),
    (
        "mars_rover_dqn",
        [
            "algo.epsilon_schedule=episode",
            "algo.train_on=episode_end",
            "algo.optimizer=adadelta",
            "algo.loss=l2",
            "algo.double_dqn=false",
        ],
    ),
    (
        "walker_reinforce",
        ["env.observation=index", "algo.baseline=true", "algo.max_grad_norm=1.0"],
    ),
    ("lander_ppo", ["algo.anneal_lr=true", "algo.critic_loss=smooth_l1"]),
    ("lander_dqn", ["collector.workers=2", "collector.sync=false"]),
    (
        "lander_pqn",
        [
            "algo.epsilon_per_world=true",
            "algo.optimizer=adam",
            "algo.layer_norm=false",
            "algo.lr_end=null",
            "algo.on_nonfinite=skip",
        ],
    ),
    ("mars_rover_dqn", ["device=auto"]),  # cpu here: no GPU
    ("walker_mujoco_ppo", ["env.max_steps=20", "+env.options.vary_physics=false"]),
]


def _records_video(index: int) -> bool:
    name, extra = VARIANTS[index]
    return name in VIDEOS and not extra


class Variants:
    """Each variant trained at most once per test session, by whichever test asks first, on any
    xdist worker (a lock per variant in the session's shared folder): its exit code, folder and
    the config keys it read."""

    def __init__(self, root: Path):
        self.root = root

    def run(self, index: int) -> dict:
        record = self.root / f"{index}.json"
        with FileLock(f"{record}.lock"):
            if not record.exists():
                name, extra = VARIANTS[index]
                folder = self.root / f"run{index}"
                overrides = [*tiny(name, video=_records_video(index)), *extra]
                with tracking_reads() as reads:
                    code = cli("train", f"experiment={name}", f"run_dir={folder}", *overrides)
                result = {"code": code, "folder": str(folder), "reads": sorted(reads)}
                record.write_text(json.dumps(result))
            return json.loads(record.read_text())


@pytest.fixture(scope="session")
def variants(tmp_path_factory, worker_id) -> Variants:
    base = tmp_path_factory.getbasetemp()
    root = (base if worker_id == "master" else base.parent) / "experiment-variants"
    root.mkdir(exist_ok=True)
    return Variants(root)


@pytest.mark.parametrize(
    "index", range(len(VARIANTS)), ids=[" ".join([n, *o]) for n, o in VARIANTS]
)
def test_experiment_runs_end_to_end(index, variants):
    result = variants.run(index)
    assert result["code"] == 0
    folder = Path(result["folder"])
    summary = json.loads((folder / "summary.json").read_text())
    assert "eval/mean_return" in summary and "time/total_s" in summary
    assert (folder / "config.yaml").exists() and (folder / "metrics.csv").exists()
    assert any((folder / "checkpoints").iterdir())
    if _records_video(index):  # where MuJoCo renders; elsewhere the run names the cause
        videos = list(folder.glob("videos/final-*.mp4"))
        if renderer_problem() is None:
            assert videos and all(video.stat().st_size > 0 for video in videos)
        else:
            assert not videos and summary["video/skipped"]


def _schemas_in(node, found: set[type]) -> None:
    if dataclasses.is_dataclass(node):
        found.add(type(node))
        for f in dataclasses.fields(node):
            _schemas_in(getattr(node, f.name), found)


def test_every_config_key_is_read_by_something(variants):
    """A key nothing reads is a lie in the config (TorchRL's DQN example has one). The reads are
    those of every variant's run (trained here if no test has yet)."""
    # from the last variant back: the end-to-end tests, in collection order, take them from the
    # first on (on another worker), and each is trained once either way
    indices = reversed(range(len(VARIANTS)))
    reads = {tuple(read) for index in indices for read in variants.run(index)["reads"]}
    used: set[type] = set()
    with untracked():
        for name, extra in VARIANTS:
            _schemas_in(compose_run([f"experiment={name}", *extra]).cfg, used)
    unread = sorted(
        f"{schema.__name__}.{f.name}"
        for schema in used
        for f in dataclasses.fields(schema)
        if (schema.__name__, f.name) not in reads
    )
    assert not unread, f"config keys read by nothing: {unread}"
