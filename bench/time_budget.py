"""Where a whole `lander_dqn` run's wall clock goes: the run exactly as `make train` runs it
(videos included), sampled by py-spy (wall-clock samples, idle included, so the parts add up to
the run's time), each sample put in the first part its stack reaches, from the most specific:

    video, evaluation (validation, confirmation, test episodes), checkpoints, logging, priority
    updates, target network, optimizer step, backward, gradient clipping, loss forward, replay
    sampling, replay extend, n-step windows, policy calls in collection, env steps, collector
    (the rest of an iteration), the loop's own Python (dqn.train), start-up (imports, config,
    building), other

    .venv/bin/python -m bench.time_budget [--seed S] [--rate HZ] [--no-write] [-- OVERRIDES...]

Writes the section ``time_budget`` of bench/results.md (and its record's tables) with the
machine, the load at the start and the command. The sampling costs the run a few percent.
"""

from __future__ import annotations

import argparse
import collections
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.common import markdown_table, train_command, write_section

EXPERIMENT = "lander_dqn"
COMMAND = ".venv/bin/python -m bench.time_budget"
PARTS = [
    # (part, any of these substrings in a frame of the stack), most specific first
    (
        "torch.compile compiling",
        [
            "torch/_inductor/compile_fx.py",
            "convert_frame.py",
            "torch/_inductor/codecache.py",
            "torch/_inductor/async_compile",
        ],
    ),
    ("video", ["rlpipe/run/video.py", "render (", "imageio"]),
    ("evaluation", ["rlpipe/run/evaluate.py"]),
    ("checkpoints", ["rlpipe/run/checkpoint.py"]),
    ("logging", ["rlpipe/run/tracking.py"]),
    ("priority updates", ["update_priorities", "segment_tree.py"]),
    ("target network", ["torchrl/objectives/utils.py"]),
    ("optimizer step", ["torch/optim/"]),
    ("backward", ["backward (torch/", "torch/autograd/"]),
    ("gradient clipping", ["clip_grad"]),
    (
        "loss forward",
        [
            "rlpipe/parts/losses.py",
            "torchrl/objectives/dqn.py",
            "loss_value",
            "torch/_dynamo/",
            "torch/_functorch/",
            "torch/_inductor/",
        ],
    ),
    ("replay sampling", ["sample (torchrl/data/replay_buffers"]),
    ("replay extend", ["extend (torchrl/data/replay_buffers", "transitions (rlpipe"]),
    ("n-step windows", ["NStepReturns", "__call__ (rlpipe/parts/replay.py"]),
    ("policy calls in collection", ["torchrl/modules/", "tensordict/nn/"]),
    ("env steps", ["envs/lander/", "mujoco"]),
    ("collector (the rest)", ["torchrl/collectors/"]),
    ("the loop's own Python", ["train (rlpipe/algos/dqn.py"]),
    ("start-up (imports, config, building)", ["_find_and_load", "compose_run", "check_compatible"]),
]


def part_of(stack: str) -> str:
    for name, needles in PARTS:
        if any(needle in stack for needle in needles):
            return name
    return "other"


def budget(raw: Path, rate: float) -> dict[str, float]:
    """Seconds per part of the run's main thread from py-spy's raw (collapsed) output,
    ``frame;frame;... count`` (the main thread's stacks start at the console script's
    ``<module>``; other threads', idle all along, at ``threading.py``)."""
    seconds: dict[str, float] = collections.Counter()
    for line in raw.read_text().splitlines():
        stack, _, count = line.rpartition(" ")
        if stack.startswith("<module> (") and count.isdigit():
            seconds[part_of(stack)] += int(count) / rate
    return dict(seconds)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rate", type=int, default=50, help="py-spy samples per second")
    parser.add_argument("--no-write", action="store_true", help="print, write nothing")
    parser.add_argument("overrides", nargs="*", help="more overrides of the run")
    args = parser.parse_args(argv)
    spy = shutil.which("py-spy") or str(Path(sys.executable).with_name("py-spy"))
    if not Path(spy).exists():
        parser.error("py-spy is not installed; allowed: pip install py-spy (in .venv)")
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        folder, raw = Path(tmp) / "run", Path(tmp) / "profile.txt"
        run = train_command(EXPERIMENT, args.seed, folder, args.overrides)
        run = [r for r in run if r != "logger.progress=never"]  # as make train runs it
        start = time.perf_counter()
        done = subprocess.run(
            [spy, "record", "--idle", "--format", "raw", "--rate", str(args.rate), "--output",
             str(raw), "--", *run],
            capture_output=True, text=True,
        )  # fmt: skip
        wall = time.perf_counter() - start
        if done.returncode != 0:
            print(done.stderr[-3000:], file=sys.stderr)
            return 1
        seconds = budget(raw, args.rate)
    sampled = sum(seconds.values())
    rows = [
        [name, f"{s:.1f}", f"{100 * s / sampled:.1f}%"]
        for name, s in sorted(seconds.items(), key=lambda kv: -kv[1])
    ]
    rows.append(["all sampled", f"{sampled:.1f}", "100%"])
    body = (
        f"One `{EXPERIMENT}` run, seed {args.seed}, as `make train` runs it (videos included), "
        f"under py-spy at {args.rate:g} Hz (wall-clock samples of its main thread, idle "
        f"included): {wall:.0f} s "
        f"from the command to its end, load average {load:.2f} at the start. Each sample is "
        "put in the first part its stack reaches, from the most specific (bench/time_budget.py, "
        "PARTS).\n\n" + markdown_table(["part", "seconds", "share"], rows)
    )
    print(body)
    if not args.no_write:
        write_section("time_budget", body, COMMAND)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
