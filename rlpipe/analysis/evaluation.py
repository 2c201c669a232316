"""`rlpipe eval RUN_DIR`: the delivered policy (or the checkpoint named) on the run's test
episodes (the held-out stream its final evaluation used), printed and kept in eval/."""

from __future__ import annotations

import datetime as dt
from typing import Any

from rlpipe.run import worlds
from rlpipe.run.evaluate import recorded_episodes
from rlpipe.run.fileio import write_json
from rlpipe.run.folder import RunFolder

from .policies import checkpoint_policy, run_checkpoint


def evaluate_run(
    run_dir: str,
    episodes: int | None = None,
    video: int | None = None,
    checkpoint: str = "delivered",
) -> dict[str, Any]:
    """``episodes`` test episodes (default eval.test_episodes: then the same episodes, and for
    the delivered policy the same figures, as summary.json's eval/*)."""
    run = RunFolder.open(run_dir)
    cfg, payload = run_checkpoint(run_dir, checkpoint)
    episodes = episodes or cfg.eval.test_episodes
    env = worlds.episodes_env(cfg, "test", episodes)
    try:
        policy = checkpoint_policy(cfg, payload, env)
        stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        done = recorded_episodes(env, policy, episodes, video or 0, run.videos, f"eval-{stamp}")
    finally:
        env.close()
    result: dict[str, Any] = {
        **done.stats.summary(),
        "checkpoint/kind": payload.get("kind", "step"),
        "checkpoint/frames": payload["frames"],
    }
    result.update({f"video/{i}": str(path) for i, path in enumerate(done.videos)})
    if done.skipped:
        result["video/skipped"] = done.skipped
    (run.path / "eval").mkdir(exist_ok=True)
    write_json(run.path / "eval" / f"eval-{stamp}.json", result)
    return result
