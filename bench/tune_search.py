"""One real `rlpipe tune` search on this machine, measured: its trials (completed, pruned), the
wall clock, the best trial's validation score against the preset's own parameters trained
under the same budget, and both delivered policies on the same test episodes.

The search is the command a user types (`rlpipe tune experiment=NAME tune.trials=N ...`, the
space of configs/tune/NAME.yaml), each trial at a reduced budget (``--frames``); the preset's
own run is `rlpipe train experiment=NAME` with the same overrides, so its validation and test
episodes are the trials' ones (same seed). The objective is the best validation score
(rlpipe/scale/tune_trials.py); the test figures, used for no decision, say whether the search's
choice holds on fresh episodes. The 1-minute load average is sampled every 30 s during the
search (the machine may be shared: above 2 on 2 cores, other processes took CPU).

    .venv/bin/python -m bench.tune_search [--experiment lander_dqn] [--trials 10]
        [--frames 80000] [--jobs 1] [--seed 0] [--folder runs/bench-tune] [--section tune]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml

from bench.common import RESULTS, markdown_table, write_section

RLPIPE = str(Path(sys.executable).with_name("rlpipe"))


def budget(frames: int) -> list[str]:
    """The overrides every trial and the preset's own run share: the reduced budget."""
    return [
        f"collector.total_frames={frames}",
        "eval.every_frames=10000",
        "eval.episodes=50",
        "eval.num_envs=50",
        "eval.confirm_episodes=100",
        "eval.test_episodes=200",
        "eval.video_episodes=0",
        "eval.stop_at_goal=false",
        "algo.compile=false",  # ~30 s of compiling per trial would be a third of its budget
        "logger.wandb.mode=disabled",
        "logger.progress=never",
    ]


def _sample_load(samples: list[float], stop: threading.Event) -> None:
    while not stop.wait(30.0):
        samples.append(os.getloadavg()[0])


def _run(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def _figures(run_dir: Path) -> dict:
    summary = json.loads((run_dir / "summary.json").read_text())
    return {
        "mean": summary["eval/mean_return"],
        "low": summary["eval/mean_return_low"],
        "high": summary["eval/mean_return_high"],
        "rate": summary.get("eval/success_rate"),
        "frames": summary["train/frames"],
    }


def _best_validation(run_dir: Path) -> tuple[float, ...]:
    import torch

    best = sorted((run_dir / "checkpoints").glob("best_*.pt"))[-1]
    return tuple(torch.load(best, map_location="cpu", weights_only=False)["score"]["score"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--experiment", default="lander_dqn")
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--frames", type=int, default=80_000, help="frames per trial")
    parser.add_argument("--jobs", type=int, default=1, help="trials at once (tune.jobs)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--folder", default="runs/bench-tune", help="replaced if it exists")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an override for every trial and the preset's own run (e.g. "
        "eval.goal_success_rate=0.75, so that the objective is the success rate)",
    )
    parser.add_argument(
        "--section",
        default="tune",
        help="the results.md section to write (another search keeps the default's section)",
    )
    args = parser.parse_args()
    from rlpipe.scale.tune_trials import objective

    root = Path(args.folder).resolve()
    shutil.rmtree(root, ignore_errors=True)
    fixed = [f"experiment={args.experiment}", f"seed={args.seed}", *budget(args.frames), *args.set]
    samples, stop = [os.getloadavg()[0]], threading.Event()
    sampler = threading.Thread(target=_sample_load, args=(samples, stop), daemon=True)
    sampler.start()
    tune = [RLPIPE, "tune", *fixed, f"tune.trials={args.trials}", f"tune.jobs={args.jobs}"]
    tune_s = _run([*tune, "tune.warmup_frames=20000", f"run_dir={root / 'search'}"])
    stop.set()
    own_s = _run([RLPIPE, "train", *fixed, f"run_dir={root / 'preset'}"])
    preset = yaml.safe_load((root / "search" / "best.yaml").read_text())
    best_dir = Path(preset["about"]["run_dir"])
    with open(root / "search" / "trials.csv") as handle:
        states = [line.split(",")[1] for line in handle.read().splitlines()[1:]]
    episodes = 50
    own_score = _best_validation(root / "preset")
    rows = []
    for label, run_dir, score, seconds in (
        (f"best trial ({preset['about']['trial']})", best_dir, None, None),
        ("preset's own parameters", root / "preset", own_score, own_s),
    ):
        score = score or tuple(preset["about"]["validation_score"])
        test = _figures(run_dir)
        rate = "-" if test["rate"] is None else f"{test['rate']:.1%}"
        rows.append(
            [
                label,
                f"{objective(score, episodes):.4f}",
                " / ".join(f"{v:.3g}" for v in score),
                f"{test['mean']:.1f} [{test['low']:.1f}, {test['high']:.1f}]",
                rate,
                "-" if seconds is None else f"{seconds:.0f}",
            ]
        )
    params = ", ".join(f"`{k}={v}`" for k, v in preset["about"]["params"].items())
    counts = {s: states.count(s) for s in sorted(set(states))}
    body = "\n".join(
        [
            f"`rlpipe tune experiment={args.experiment} tune.trials={args.trials} "
            f"tune.jobs={args.jobs}` over configs/tune/{args.experiment}.yaml, each trial "
            f"{args.frames} frames (validation every 10k frames on 50 episodes, median pruner "
            "after 3 trials and 20k frames, TPE after 4 random trials), seed "
            f"{args.seed}"
            + (f", with {' '.join(f'`{o}`' for o in args.set)}" if args.set else "")
            + f": {len(states)} trials ("
            + ", ".join(f"{n} {s}" for s, n in counts.items())
            + f") in **{tune_s / 60:.1f} min** of wall clock; the preset's own parameters "
            f"under the same budget: {own_s / 60:.1f} min. Load average (1 min) during the "
            f"search: mean {sum(samples) / len(samples):.1f}, max {max(samples):.1f} "
            f"({len(samples)} samples; 2 cores).",
            "",
            markdown_table(
                [
                    "run",
                    "objective",
                    "best validation (success rate / mean return)",
                    "test mean return (200 episodes, delivered)",
                    "test landed",
                    "seconds",
                ],
                rows,
            ),
            "",
            f"Best parameters: {params}. The validation score is what the search selected on "
            "(50 episodes, optimistic for the winner of several trials); the test episodes "
            "are fresh and decide nothing. `rlpipe report` of the search folder draws the "
            "objective by trial, Optuna's parameter importances and the best curves.",
        ]
    )
    command = "python -m bench.tune_search " + " ".join(sys.argv[1:])
    write_section(args.section, body, command.strip())
    print(body)
    print(f"written to {RESULTS}")


if __name__ == "__main__":
    main()
