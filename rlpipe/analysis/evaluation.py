"""`rlpipe eval RUN_DIR`: evaluate a run's latest checkpoint, print and keep the figures."""

from __future__ import annotations

import datetime as dt
from typing import Any

from rlpipe.algos.registry import ALGOS
from rlpipe.config import RlpipeError
from rlpipe.run import checkpoint, worlds
from rlpipe.run.evaluate import recorded_episodes
from rlpipe.run.fileio import write_json
from rlpipe.run.folder import RunFolder
from rlpipe.run.session import compose_resume


def evaluate_run(
    run_dir: str, episodes: int | None = None, video: int | None = None
) -> dict[str, Any]:
    run = RunFolder.open(run_dir)
    composed = compose_resume(run_dir, [])
    cfg = composed.cfg
    latest = checkpoint.latest(run.checkpoints)
    if latest is None:
        raise RlpipeError(
            f"run folder {run_dir!r} has no checkpoint yet; allowed: a run that "
            "saved at least one checkpoint"
        )
    payload = checkpoint.load(latest, composed.experiment)
    episodes = episodes or cfg.eval.episodes
    record = video or 0
    env = worlds.make_env(
        cfg.env, num_envs=min(cfg.eval.num_envs, episodes), seed=cfg.seed + worlds.EVAL_SEED_OFFSET
    )
    policy = ALGOS[cfg.algo.name].policy(cfg, payload["state"], env)
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    done = recorded_episodes(env, policy, episodes, record, run.videos, f"eval-{stamp}")
    result: dict[str, Any] = {**done.stats.summary(), "checkpoint/frames": payload["frames"]}
    result.update({f"video/{i}": str(path) for i, path in enumerate(done.videos)})
    if done.skipped:
        result["video/skipped"] = done.skipped
    (run.path / "eval").mkdir(exist_ok=True)
    write_json(run.path / "eval" / f"eval-{stamp}.json", result)
    return result
