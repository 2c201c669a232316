"""Prioritized against uniform replay and soft against hard target updates: a sweep over seeds
of the MuJoCo lander DQN, each variant's greedy evaluation curve (mean and band over seeds).

    .venv/bin/python -m bench.dqn_variants [--seeds 3] [--frames 200000]

Writes bench/dqn_variants.png and its section of bench/results.md.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from bench.common import markdown_table, write_section

VARIANTS = {
    "uniform, soft (tau 0.005)": [],
    "prioritized, soft": ["algo.prioritized=true"],
    "uniform, hard (every 250)": ["algo.target_update=hard", "algo.hard_update_period=250"],
}


def curves(sweep: Path) -> tuple[np.ndarray, np.ndarray, list[dict]]:
    """Frames, eval returns [seeds, evals] and the summaries of a sweep's runs."""
    jobs = json.loads((sweep / "sweep.json").read_text())["jobs"]
    returns, steps, summaries = [], None, []
    for job in jobs:
        with open(Path(job["run_dir"]) / "metrics.csv", newline="") as handle:
            rows = [r for r in csv.DictReader(handle) if r.get("eval/mean_return")]
        steps = np.array([int(r["step"]) for r in rows])
        returns.append([float(r["eval/mean_return"]) for r in rows])
        summaries.append(json.loads((Path(job["run_dir"]) / "summary.json").read_text()))
    width = min(len(r) for r in returns)
    return steps[:width], np.array([r[:width] for r in returns]), summaries


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=200_000)
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    exe = str(Path(sys.executable).with_name("rlpipe"))
    seeds = ",".join(str(s) for s in range(args.seeds))
    fig, ax = plt.subplots(figsize=(7, 4))
    table = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, (name, extra) in enumerate(VARIANTS.items()):
            sweep = Path(tmp) / str(i)
            subprocess.run(
                [
                    exe,
                    "train",
                    "-m",
                    "experiment=lander_dqn",
                    f"seed={seeds}",
                    f"collector.total_frames={args.frames}",
                    "eval.stop_at_goal=false",
                    "eval.every_frames=20000",
                    "eval.video_episodes=0",
                    "logger.wandb.mode=disabled",
                    "logger.progress=never",
                    f"run_dir={sweep}",
                    *extra,
                ],
                check=True,
                capture_output=True,
            )
            steps, returns, summaries = curves(sweep)
            mean, std = returns.mean(axis=0), returns.std(axis=0)
            ax.plot(steps, mean, label=name)
            ax.fill_between(steps, mean - std, mean + std, alpha=0.2)
            final = [s["eval/mean_return"] for s in summaries]
            success = [s["eval/success_rate"] for s in summaries]
            table.append(
                [
                    name,
                    f"{np.mean(final):.1f} +- {np.std(final):.1f}",
                    f"{np.mean(success):.2f}",
                    f"{returns.max(axis=1).mean():.1f}",
                    f"{np.mean([s['time/total_s'] for s in summaries]):.0f}",
                ]
            )
    ax.axhline(200, color="grey", linestyle="--", linewidth=0.8)
    ax.set_xlabel("frames")
    ax.set_ylabel("greedy mean return (100 episodes)")
    ax.set_title(f"lander_dqn variants, mean and +-1 std over {args.seeds} seeds")
    ax.legend()
    fig.tight_layout()
    out = Path(__file__).with_name("dqn_variants.png")
    fig.savefig(out, dpi=120)
    body = markdown_table(
        ["variant", "final return", "final success", "best eval (mean)", "run s"], table
    )
    body += (
        f"\n\n![variants](dqn_variants.png)\n\n{args.frames} frames per run, seeds 0 to "
        f"{args.seeds - 1}. Load average (5 min) at the end: {os.getloadavg()[1]:.1f} (2 cores; "
        "the machine may be shared)."
    )
    command = f".venv/bin/python -m bench.dqn_variants --seeds {args.seeds} --frames {args.frames}"
    write_section("dqn_variants", body, command=command)
    print(body)


if __name__ == "__main__":
    main()
