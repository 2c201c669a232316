"""Convert a DQN checkpoint of format 2 to format 3 (rlpipe/run/checkpoint.py), in place: load
it, move its one "state" dict's entries to the run state ("run") and the named modules
("modules"), save it again. Nothing is retrained; the networks, the optimizer and the
generators are the same tensors and states. It converted policies/lander_dqn's checkpoint.

    .venv/bin/python scripts/upgrade_checkpoint.py RUN_DIR/checkpoints/FILE.pt [...]

What format 2 did not hold comes from the run folder's config: where a checkpoint predates
saved learning-rate schedules, the schedule stepped once per batch its frames count (as format 2
resumed it). A step or confirmed checkpoint does not know the best validation score (format 2
read it from the best file): the converted one starts without, as a format-2 resume of a
folder without a best file did.
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from rlpipe.config import RlpipeError
from rlpipe.parts.update import linear_lr, step_schedule
from rlpipe.run import checkpoint
from rlpipe.run.fileio import atomic_open
from rlpipe.run.progress import RunState
from rlpipe.run.session import compose_resume

CROSSING = ("first_crossing/frames", "first_crossing/seconds")


def run_state(old: dict, payload: dict) -> dict:
    """Format 2's counters, recent returns, goal and first crossing as a RunState's dict."""
    crossing = old.get("first_crossing", {})
    state = RunState()
    state.load_state_dict(
        {
            "progress": {"resumes": 0, **old["progress"]},
            "recent": old["recent_returns"],
            "solved": [crossing["solved/episodes"], crossing["solved/frames"]]
            if "solved/episodes" in crossing
            else None,
            "first_crossing": {k: crossing[k] for k in CROSSING if k in crossing},
            "confirmations": crossing.get("confirm/attempts", 0),
            "goal": old.get("goal", {}),
            "best_score": payload["score"]["score"] if payload["kind"] == "best" else None,
            "eval_seconds": old.get("eval_seconds", 0.0),
        }
    )
    return state.state_dict()


def modules(old: dict, cfg, frames: int) -> dict:
    """Format 2's DQN entries under format 3's module names."""
    if "schedule" in old:
        schedule = old["schedule"]
    else:
        dummy = torch.optim.SGD([torch.zeros(1, requires_grad=True)], lr=cfg.algo.lr)
        stepped = linear_lr(dummy, cfg.algo.lr, cfg.algo.lr_end, cfg)
        for _ in range(frames // cfg.collector.frames_per_batch):
            step_schedule(stepped)
        schedule = stepped.state_dict()
    found = {
        "actor": old["actor"],
        "loss": old["loss"],
        "optimizer": old["optimizer"],
        "schedule": schedule,
        "exploration": {"eps": float(old["epsilon"])},  # parts.exploration.Epsilon
    }
    if "replay" in old:
        found["replay"] = old["replay"]
    if old.get("env_generators") is not None:
        found["env_generators"] = {"states": old["env_generators"]}
    return found


def upgrade(path: Path) -> None:
    payload = torch.load(path, map_location="cpu", weights_only=False)
    if payload.get("format") != 2:
        raise RlpipeError(f"{str(path)!r} is of format {payload.get('format')!r}; allowed: 2")
    cfg = compose_resume(str(path.parent.parent), []).cfg
    if cfg.algo.name != "dqn":
        raise RlpipeError(f"{str(path)!r} is of algo {cfg.algo.name}; allowed: dqn")
    old = payload.pop("state")
    payload["run"] = run_state(old, payload)
    payload["modules"] = modules(old, cfg, payload["frames"])
    payload["format"] = checkpoint.CHECKPOINT_FORMAT
    with atomic_open(path, "wb") as handle:
        torch.save(payload, handle)
    checkpoint.load(path, payload["experiment"])  # reads back as format 3
    print(f"{path}: format 2 -> {checkpoint.CHECKPOINT_FORMAT}")


if __name__ == "__main__":
    for name in sys.argv[1:]:
        upgrade(Path(name))
