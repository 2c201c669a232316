"""DQN presets against their goals over seeds: `lander_dqn` (greedy mean >= 200 and >= 95 %
landed), and the student paper's two tasks (../shared/seeds/001), its own agent reproduced
faithfully against rlpipe's tuned DQN, landing success rates against the paper's 75 %.

    .venv/bin/python -m bench.dqn_goals [--seeds 3] [--jobs 1] [--experiments NAME ...]

Each run is the real `rlpipe train experiment=NAME seed=S` (W&B off, no videos). Presets with a
goal stop once their greedy evaluation over 100 episodes meets it; the faithful paper agents
train their whole budget. `direct_tuned_before` runs the tuned direct landing with the Huber
loss and -0.3 per step it had before (RUNS), the ablation behind those two settings. Writes its
section of bench/results.md.
"""

from __future__ import annotations

import argparse
import os
from concurrent.futures import ThreadPoolExecutor

from bench.common import markdown_table, run_experiment, write_section

PAPER_SUCCESS = 0.75
"""The paper's reported landing success rate (direct landing)."""
RUNS = {
    "lander_dqn": ("lander_dqn", ()),
    "direct": ("paper_direct_landing", ()),
    "direct_tuned": ("paper_direct_landing_tuned", ()),
    "direct_tuned_before": (
        "paper_direct_landing_tuned",
        ("algo.loss=huber", "env.options.time_penalty=0.3"),
    ),
    "stable": ("paper_stable_control", ()),
    "stable_tuned": ("paper_stable_control_tuned", ()),
}
"""Run name -> (experiment, overrides). direct_tuned_before: the tuned preset with the Huber loss
and -0.3 per step it had before 2026-12-13 (the ablation behind its loss and time penalty).
lander_dqn with the Huber loss it had before is in the dqn_vs_sb3 section (git 1e509ac)."""


def per_seed(values: list, fmt: str) -> str:
    return " / ".join("not met" if v is None else format(v, fmt) for v in values)


def row(name: str, summaries: list[dict]) -> list[str]:
    return [
        name,
        per_seed([s["eval/success_rate"] for s in summaries], ".0%"),
        per_seed([s["eval/mean_return"] for s in summaries], ".1f"),
        per_seed([s["best/success_rate"] for s in summaries], ".0%"),
        per_seed([s.get("goal/frames") for s in summaries], ","),
        per_seed([s.get("goal/train_seconds") for s in summaries], ".0f"),
        per_seed([s["time/total_s"] for s in summaries], ".0f"),
    ]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--experiments", nargs="*", choices=list(RUNS), default=list(RUNS))
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time (each uses a core)")
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    jobs = [(name, seed) for name in args.experiments for seed in range(args.seeds)]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:  # each job is a subprocess
        futures = {
            job: pool.submit(
                run_experiment,
                RUNS[job[0]][0],
                job[1],
                ("eval.video_episodes=0", *RUNS[job[0]][1]),
                best_success=True,
            )
            for job in jobs
        }
        summaries = {job: future.result() for job, future in futures.items()}
    table = []
    for name in args.experiments:
        experiment, extra = RUNS[name]
        label = experiment + (f" ({', '.join(extra)})" if extra else "")
        table.append(row(label, [summaries[name, seed] for seed in range(args.seeds)]))
    header = ["run", "final success", "final mean return", "best evaluation"]
    header += ["goal met at frames", "train s to goal", "run s"]
    body = markdown_table(header, table)
    body += (
        f"\n\nPer seed, seeds 0 to {args.seeds - 1}. Success is the task's own test (land: at "
        "rest on the pad; direct landing: "
        "touchdown on the legs with |vx|, |vy| <= 30 px/s and within 11.5 deg of upright; stable "
        "control: inside the scene, upright and slow until the time limit), greedy, over 100 "
        "episodes on the evaluation env. Final = the run's final evaluation, 100 more episodes "
        "after training stopped (at the goal for the tuned presets, else at the end of the "
        "budget); best = the best point of the run's evaluation curve (the final evaluation "
        "counts where no evaluation during training holds its step). The paper reports "
        f"{PAPER_SUCCESS:.0%} successful landings. {args.jobs} run(s) at a time; load average "
        f"{load_before:.2f} before, {os.getloadavg()[0]:.2f} after (2 cores), so run seconds "
        "are those of a shared machine when jobs > 1."
    )
    chosen = (
        "" if args.experiments == list(RUNS) else " --experiments " + " ".join(args.experiments)
    )
    command = f".venv/bin/python -m bench.dqn_goals --seeds {args.seeds} --jobs {args.jobs}{chosen}"
    write_section("dqn_goals", body, command=command)
    print(body)


if __name__ == "__main__":
    main()
