"""The MuJoCo walker's learning goals, measured under rlpipe's evaluation protocol:
policy iteration on the 16-state model estimated from the physics, REINFORCE from the state
index, PPO on the joints with the 4 discrete actions and with continuous joint targets.

Each run is the preset as a user runs it (`rlpipe train experiment=NAME seed=S`, W&B and videos
off). Its figures are those of its delivered policy on its test episodes (summary.json:
eval.test_episodes = 100 on stream (seed, test), one round of 100 walkers, so for a seed every
method plays the very same 100 episodes), and, measured here on those episodes
(rlpipe.analysis.walking), the torso's forward speed; the learned-model run also plays the
lecture's gait on them. Per run: means with bootstrap 95% intervals (rlpipe.run.stats); across
seeds: the interquartile mean with its stratified bootstrap 95% interval
(rlpipe.analysis.seeds.iqm_interval).

Goals: (1) REINFORCE's return >= 95% of the learned-model policy iteration's; (2) continuous PPO
walks faster than the best discrete gait (the learned-model gait, the lecture's, REINFORCE's,
discrete PPO's). The seeds run interleaved (seed 0 of every method, then seed 1, ...) so that
the machine's load falls on all alike; the 1-minute load average is in the table.

    .venv/bin/python -m bench.walker_learning [--seeds 5] [--only NAME ...]
        [--override NAME:KEY=VALUE ...] [--no-write]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench import records
from bench.common import add_override_option, parse_overrides, train_command, write_section

EXPERIMENTS = (
    "walker_mujoco_policy_iteration",
    "walker_mujoco_reinforce",
    "walker_mujoco_ppo",
    "walker_mujoco_ppo_continuous",
)
PI, CONTINUOUS = EXPERIMENTS[0], EXPERIMENTS[3]
GOALS = {
    "walker_mujoco_reinforce": {"fraction": 0.95},
    CONTINUOUS: {"text": "walks faster than every discrete gait on the same episodes"},
}
QUIET = ("eval.video_episodes=0",)


def parse_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 of every method")
    parser.add_argument(
        "--only", nargs="*", default=list(EXPERIMENTS), choices=EXPERIMENTS, metavar="NAME"
    )
    add_override_option(parser, "walker_mujoco_ppo:collector.total_frames=50000")
    parser.add_argument(
        "--no-write", action="store_true", help="print the section, leave results.md as it is"
    )
    return parser.parse_args()


def train(name: str, seed: int, folder: Path, extra: list[str]) -> float:
    """One run through the real `rlpipe` command; its wall-clock seconds."""
    command = train_command(name, seed, folder, (*QUIET, *extra))
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - start


def measure(name: str, folder: Path) -> dict:
    """The run's summary, its delivered policy's walks on its test episodes, and the lecture
    gait's on the same episodes for the learned-model run."""
    from rlpipe.analysis.policies import run_policy
    from rlpipe.analysis.walking import walk
    from rlpipe.run import worlds
    from rlpipe.run.reading import load_run
    from rlpipe.run.seeding import stream
    from rlpipe.tabular.gaits import lecture_policy
    from rlpipe.tabular.runs import TablePolicy

    summary = json.loads((folder / "summary.json").read_text())
    with open(folder / "metrics.csv", newline="") as handle:  # the validation curve
        summary["curve"] = [
            (float(row["step"]), float(row["eval/mean_return"]))
            for row in csv.DictReader(handle)
            if row.get("eval/mean_return")
        ]
    cfg = load_run(str(folder)).cfg
    episodes = cfg.eval.test_episodes
    cfg, env, policy = run_policy(str(folder), num_envs=min(cfg.eval.num_envs, episodes))
    try:
        summary |= walk(env, policy, episodes).summary("walk")
        if name == PI:
            worlds.reseed(env, stream(cfg.seed, "test"))
            lecture = TablePolicy(lecture_policy(cfg.algo.gamma))
            summary |= walk(env, lecture, episodes).summary("lecture_walk")
    finally:
        env.close()
    return summary


def main() -> None:
    args = parse_args()
    from bench.walker_report import report

    extra = parse_overrides(args.override, EXPERIMENTS)
    start, runs = time.perf_counter(), {name: [] for name in args.only}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(args.seeds):
            for name in args.only:
                folder = Path(tmp) / f"{name}-{seed}"
                before = os.getloadavg()[0]
                seconds = train(name, seed, folder, extra[name])
                result = measure(name, folder)
                result |= {"seed": seed, "run_s": seconds}
                result["load"] = f"{before:.1f} / {os.getloadavg()[0]:.1f}"
                runs[name].append(result)
                print(f"[walker_learning] {name} seed {seed}: {seconds:.0f} s", flush=True)
    wall = time.perf_counter() - start
    body = report(runs, extra, wall)
    print(body)
    if not args.no_write:
        command = " ".join([".venv/bin/python -m bench.walker_learning", *sys.argv[1:]])
        records.write("walker_learning", command, record_groups(runs, extra))
        write_section("walker_learning", body, command=command)


def record_groups(runs: dict[str, list[dict]], extra: dict[str, list[str]]) -> list[dict]:
    """The runs as record groups; continuous PPO's goal (faster than every discrete gait on
    any seed, the lecture's included) is judged here, per run, as ``bench/meets``."""
    discrete = [r["walk/mean_speed"] for n, rs in runs.items() if n != CONTINUOUS for r in rs]
    discrete += [r["lecture_walk/mean_speed"] for r in runs.get(PI, [])]
    groups = []
    for name, rs in runs.items():
        rs = [{k: v for k, v in r.items() if not k.startswith("result/")} for r in rs]
        goal = GOALS.get(name, {})
        if name == CONTINUOUS:
            rs = [
                r | {"bench/meets": bool(discrete) and r["walk/mean_speed"] > max(discrete)}
                for r in rs
            ]
        groups.append(records.group(name, rs, goal, extra.get(name, [])))
    return groups


if __name__ == "__main__":
    main()
