"""The student paper's two tasks (../shared/seeds/001): its own agent, reproduced faithfully,
against rlpipe's tuned DQN, over seeds; landing success rates against the paper's 75 %.

    .venv/bin/python -m bench.paper_tasks [--seeds 3] [--jobs 1] [--experiments NAME ...]

Each run is the real `rlpipe train experiment=NAME seed=S` (W&B off, no videos). The tuned
presets stop once the greedy success rate over 100 episodes reaches their goal (95 %); the
faithful ones train their whole budget. A third direct-landing row runs the tuned preset with
the Huber loss and -0.3 per step it had before (RUNS), the ablation behind those two settings.
Writes its section of bench/results.md.
"""

from __future__ import annotations

import argparse
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from bench.common import markdown_table, run_experiment, write_section

PAPER_SUCCESS = 0.75
"""The paper's reported landing success rate (direct landing)."""
RUNS = {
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
and -0.3 per step it had before 2026-12-13 (the ablation behind its loss and time penalty)."""


def row(name: str, summaries: list[dict]) -> list[str]:
    final = [s["eval/success_rate"] for s in summaries]
    best = [max(e["success_rate"] for e in s["evaluations"]) for s in summaries]
    goal = [s.get("goal/frames") for s in summaries]
    reached = [g for g in goal if g is not None]
    frames = f", median {np.median(reached):,.0f}" if reached else ""
    return [
        name,
        " / ".join(f"{f:.0%}" for f in final),
        " / ".join(f"{b:.0%}" for b in best),
        f"{len(reached)} of {len(goal)}{frames}",
        f"{np.median([s['time/total_s'] for s in summaries]):.0f}",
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
                evaluations=True,
            )
            for job in jobs
        }
        summaries = {job: future.result() for job, future in futures.items()}
    table = []
    for name in args.experiments:
        experiment, extra = RUNS[name]
        label = experiment + (f" ({', '.join(extra)})" if extra else "")
        table.append(row(label, [summaries[name, seed] for seed in range(args.seeds)]))
    header = ["run", "final success (per seed)", "best evaluation", "goal met (frames)", "run s"]
    body = markdown_table(header, table)
    body += (
        f"\n\nSeeds 0 to {args.seeds - 1}; success = the task's own test (direct landing: "
        "touchdown on the legs with |vx|, |vy| <= 30 px/s and within 11.5 deg of upright; stable "
        "control: inside the scene, upright and slow until the time limit), greedy, over 100 "
        "episodes on the evaluation env. Final = the run's final evaluation, 100 more episodes "
        "after training stopped (at the goal for the tuned presets, else at the end of the "
        "budget); best = the best of the evaluations during training. The paper reports "
        f"{PAPER_SUCCESS:.0%} successful landings. {args.jobs} run(s) at a time; load average "
        f"{load_before:.2f} before, {os.getloadavg()[0]:.2f} after (2 cores), so run seconds "
        "are those of a shared machine when jobs > 1."
    )
    chosen = (
        "" if args.experiments == list(RUNS) else " --experiments " + " ".join(args.experiments)
    )
    command = (
        f".venv/bin/python -m bench.paper_tasks --seeds {args.seeds} --jobs {args.jobs}{chosen}"
    )
    write_section("paper_tasks", body, command=command)
    print(body)


if __name__ == "__main__":
    main()
