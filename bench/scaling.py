"""Scaling out on this machine: collected frames/s with 1 and 2 workers, local processes
(TorchRL's MultiSync/MultiAsyncCollector) beside Ray actors (RayCollector), and lander_dqn
trained through the `rlpipe` command with 1 and 2 workers (frames/s, learner updates/s, return).

(a) Collection alone: lander_dqn's policy (its Q-network, epsilon-greedy) on lander_dqn's env
    (16 worlds per worker), a weight push after every batch as in training, no learning; frames/s
    after a warm-up, at lander_dqn's 128 frames a batch and at 1024.
(b) Training: lander_dqn as a user runs it, a fixed frame budget (``--frames``), seed 0,
    evaluation only at the end; frames/s and learner updates/s from metrics.csv (the rows after
    the first, which holds torch.compile), the final greedy evaluation (100 episodes).
(c) With ``--solve``: time to the goal (greedy mean >= 200 and >= 95% landed), workers 1 and 2.

The machine is shared: the 1-minute load average before and after each figure is in the tables.

    .venv/bin/python -m bench.scaling [--frames 60000] [--solve]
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

from bench.common import markdown_table, write_section

COMMAND = ".venv/bin/python -m bench.scaling"
COLLECTION = [  # backend, workers, sync
    ("local", 1, True),
    ("local", 2, True),
    ("local", 2, False),
    ("ray", 1, True),
    ("ray", 2, True),
    ("ray", 2, False),
]
BATCH_FRAMES = (128, 1024)
WARMUP_BATCHES, MEASURE_FRAMES = 4, 32_768
TRAINING = [("local", 1, True), ("local", 2, True), ("local", 2, False), ("ray", 2, False)]


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def _label(backend: str, workers: int, sync: bool) -> str:
    if backend == "local" and workers == 1:
        return "1 in-process Collector (today's default)"
    kind = "process" if backend == "local" else "Ray actor"
    return f"{workers} {kind}{'es' if kind == 'process' and workers > 1 else ''}" + (
        f"{'s' if kind != 'process' and workers > 1 else ''}, {'sync' if sync else 'async'}"
    )


def collection_rate(backend: str, workers: int, sync: bool, frames_per_batch: int) -> float:
    """Frames/s of lander_dqn's collection alone (a weight push after every batch), one torch
    thread in this process as a run has (threads=1)."""
    import torch
    from tensordict.nn import TensorDictSequential

    from rlpipe.config import compose_run
    from rlpipe.parts import exploration, nets
    from rlpipe.run import worlds
    from rlpipe.run.progress import Progress
    from rlpipe.scale import collectors

    cfg = compose_run(
        [
            "experiment=lander_dqn",
            f"collector.backend={backend}",
            f"collector.workers={workers}",
            f"collector.sync={str(sync).lower()}",
            f"collector.frames_per_batch={frames_per_batch}",
            "collector.init_random_frames=0",
            f"collector.total_frames={10**9}",
        ]
    ).cfg
    torch.set_num_threads(cfg.threads)
    env = worlds.with_episode_returns(worlds.make_env(cfg.env, seed=cfg.seed))
    actor = nets.q_actor(cfg.algo, env)
    policy = TensorDictSequential(actor, exploration.egreedy(cfg.algo, env))
    collector = collectors.collector(cfg, env, policy, Progress())
    weights = collectors.WeightSync(cfg.collector, collector, policy)
    batches = iter(collector)
    try:
        for _ in range(WARMUP_BATCHES):
            next(batches)
            weights.after_batch()
        frames, start = 0, time.perf_counter()
        while frames < MEASURE_FRAMES:
            frames += next(batches).numel()
            weights.after_batch()
        return frames / (time.perf_counter() - start)
    finally:
        collector.shutdown()


def train(extra: list[str]) -> tuple[dict, list[dict]]:
    """lander_dqn through the real command (W&B off); its summary and metrics rows."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        command = [
            str(Path(sys.executable).with_name("rlpipe")),
            "train",
            "experiment=lander_dqn",
            "seed=0",
            f"run_dir={folder}",
            "logger.wandb.mode=disabled",
            "logger.progress=never",
            "eval.video_episodes=0",
            *extra,
        ]
        subprocess.run(command, check=True, capture_output=True)
        with open(folder / "metrics.csv") as handle:
            rows = [r for r in csv.DictReader(handle) if r.get("time/fps")]
        return json.loads((folder / "summary.json").read_text()), rows


def learning_rates(rows: list[dict]) -> tuple[float, float]:
    """Frames/s and updates/s over the log rows after the first (which holds the compile)."""
    seconds = frames = updates = 0.0
    for before, row in zip(rows, rows[1:]):
        step = float(row["step"]) - float(before["step"])
        seconds += step / float(row["time/fps"])
        frames += step
        updates += float(row["train/updates"]) - float(before["train/updates"])
    return frames / seconds, updates / seconds


def weight_push_bytes() -> int:
    """Bytes of one push of lander_dqn's policy (float32 parameters and buffers)."""
    from tensordict import TensorDict
    from tensordict.nn import TensorDictSequential

    from rlpipe.config import compose_run
    from rlpipe.parts import exploration, nets
    from rlpipe.run import worlds

    cfg = compose_run(["experiment=lander_dqn"]).cfg
    env = worlds.make_env(cfg.env, num_envs=1)
    actor = nets.q_actor(cfg.algo, env)
    policy = TensorDictSequential(actor, exploration.egreedy(cfg.algo, env))
    return int(
        sum(t.numel() * t.element_size() for t in TensorDict.from_module(policy).values(True, True))
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=60_000)
    parser.add_argument("--solve", action="store_true")
    args = parser.parse_args()
    start_load = _load()

    rows_a = []
    for backend, workers, sync in COLLECTION:
        row = [_label(backend, workers, sync)]
        for fpb in BATCH_FRAMES:
            before = _load()
            rate = collection_rate(backend, workers, sync, fpb)
            row.append(f"{rate / 1000:.1f}k")
            print(f"[scaling] collect {row[0]} fpb {fpb}: {rate:.0f} frames/s", flush=True)
        rows_a.append([*row, f"{before} / {_load()}"])

    rows_b = []
    for backend, workers, sync in TRAINING:
        before = _load()
        summary, rows = train(
            [
                f"collector.backend={backend}",
                f"collector.workers={workers}",
                f"collector.sync={str(sync).lower()}",
                f"collector.total_frames={args.frames}",
                "eval.stop_at_goal=false",
                f"eval.every_frames={10 * args.frames}",
            ]
        )
        fps, ups = learning_rates(rows)
        label = _label(backend, workers, sync)
        print(f"[scaling] train {label}: {fps:.0f} frames/s {ups:.0f} updates/s", flush=True)
        rows_b.append(
            [label, f"{fps:.0f}", f"{ups:.0f}", f"{summary['time/total_s']:.0f}",
             f"{summary['eval/mean_return']:.1f}", f"{summary['eval/success_rate']:.0%}",
             f"{before} / {_load()}"]
        )  # fmt: skip

    rows_c = []
    if args.solve:
        for workers in (1, 2):
            before = _load()
            summary, _ = train([f"collector.workers={workers}", "collector.sync=false"])
            frames = summary.get("goal/frames")
            rows_c.append(
                [_label("local", workers, False), frames or "not reached",
                 f"{summary['goal/train_seconds']:.0f}" if frames else "-",
                 f"{summary['eval/mean_return']:.1f}", f"{before} / {_load()}"]
            )  # fmt: skip

    push = weight_push_bytes()
    body = [
        "Load average (1 min) "
        f"{start_load} at the start and {_load()} at the end; the machine is shared with other "
        "engineers' jobs (2 cores: above ~2, others took part of the CPU, and every figure is "
        "lower than on a quiet machine).",
        "### (a) Collection alone: lander_dqn's policy and env (16 worlds per worker), frames/s",
        "A weight push after every batch; no learning. Ray: a local instance on loopback.",
        markdown_table(
            ["collector", "128 frames a batch (lander_dqn)", "1024 frames a batch", "load"],
            rows_a,
        ),
        f"### (b) lander_dqn training, {args.frames} frames, seed 0",
        "frames/s and learner updates/s over the log rows after the first (torch.compile); "
        "32 updates of 256 transitions per 128-frame batch, as the preset; the final greedy "
        "evaluation over 100 episodes (a fixed budget: lander_dqn reaches its goal near "
        "240k frames).",
        markdown_table(
            ["collector", "frames/s", "updates/s", "total s", "eval return", "landed", "load"],
            rows_b,
        ),
    ]
    if rows_c:
        body += [
            "### (c) Time to solve lander_dqn (greedy mean >= 200, >= 95% landed), seed 0",
            markdown_table(
                ["collector", "goal frames", "goal train s", "final return", "load"], rows_c
            ),
        ]
    body.append(
        f"One weight push of lander_dqn's policy: {push} bytes ({push // 4} float32 values)."
    )
    write_section("scaling", "\n\n".join(body), COMMAND + (" --solve" if args.solve else ""))


if __name__ == "__main__":
    main()
