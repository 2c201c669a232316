"""The lecture's lab ("Deep Q-Learning - Lunar Lander"): its DQN settings on Gymnasium's Box2D
LunarLander-v3 (`lunarlander_box2d_ng_lab`) and on rlpipe's MuJoCo lander (`lander_ng_lab`), 5 seeds
each.
"Solved" is the lab's own criterion, the last 100 training episodes averaging >= 200, checked at
every episode's end (solved/episodes: the episode it happened at); the course's public lab
reports 534 episodes. The policy at that point is then confirmed on 1000 held-out episodes and
the delivered policy tested on 1000 more, as for every rlpipe goal.

    .venv/bin/python -m bench.lab [--seeds 5] [--jobs 2] [--experiments NAME ...]
"""

from __future__ import annotations

import argparse
import os
import statistics

from bench import records
from bench.common import (
    RunStore,
    add_fresh_option,
    markdown_table,
    run_experiment,
    run_key,
    write_section,
)

LAB_EPISODES = 534
"""Episodes to solve in the course's public lab."""
EXPERIMENTS = ("lunarlander_box2d_ng_lab", "lander_ng_lab")


GOAL = {"solved": True, "text": "the lab's criterion (last 100 training episodes >= 200)"}
"""The goal of both presets, as the record says it."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (each uses a core)")
    parser.add_argument("--experiments", nargs="*", choices=EXPERIMENTS, default=list(EXPERIMENTS))
    parser.add_argument("--no-write", action="store_true", help="leave results.md as it is")
    parser.add_argument(
        "--section",
        help="results.md section to write (default: lab for both experiments, lab_NAME for one)",
    )
    add_fresh_option(parser, "lab")
    args = parser.parse_args()
    section = args.section or (
        "lab" if set(args.experiments) == set(EXPERIMENTS) else "lab_" + "_".join(args.experiments)
    )
    from rlpipe.analysis.seeds import iqm_interval

    load_before = os.getloadavg()[0]
    jobs = [(name, seed) for name in args.experiments for seed in range(args.seeds)]
    store = RunStore("lab", fresh=args.fresh)
    extra = ("eval.video_episodes=0",)
    stored = store.run_many(
        {run_key(n, s): (run_experiment, n, s, extra) for n, s in jobs}, workers=args.jobs
    )
    results = {(n, s): stored[run_key(n, s)] for n, s in jobs}
    rows, lines = [], []
    for name in args.experiments:
        runs = [results[name, seed] for seed in range(args.seeds)]
        for seed, s in enumerate(runs):
            solved = s.get("solved/episodes")
            rows.append(
                [
                    name,
                    seed,
                    "not solved" if solved is None else f"{int(solved)}",
                    "-" if solved is None else f"{int(s['solved/frames']):,}",
                    "yes" if "goal/frames" in s else "no",
                    f"{s['eval/mean_return']:.1f} [{s['eval/mean_return_low']:.1f}, "
                    f"{s['eval/mean_return_high']:.1f}]",
                    f"{100 * s['eval/success_rate']:.1f}%" if "eval/success_rate" in s else "-",
                    f"{s['eval/mean_length']:.0f}",
                    f"{int(s['train/episodes']):,}",
                    f"{int(s['train/frames']):,}",
                ]
            )
        episodes = [s["solved/episodes"] for s in runs if "solved/episodes" in s]
        if episodes:
            iqm, low, high = iqm_interval(episodes) if len(episodes) > 1 else (episodes[0],) * 3
            lines.append(
                f"- {name}: solved on {len(episodes)} of {len(runs)} seeds, median "
                f"{statistics.median(episodes):.0f} episodes, IQM {iqm:.0f} [{low:.0f}, "
                f"{high:.0f}] (the public lab: {LAB_EPISODES})"
            )
        else:
            lines.append(f"- {name}: solved on 0 of {len(runs)} seeds")
    body = "\n\n".join(
        [
            f"Seeds 0 to {args.seeds - 1}, {args.jobs} run(s) at a time, load average "
            f"{load_before:.2f} before and {os.getloadavg()[0]:.2f} after. Solved at: the "
            "training episode after which the last 100 averaged >= 200 (the lab's criterion). "
            "Confirmed: the policy then met 200 on 1000 held-out episodes. Test: the delivered "
            "policy on 1000 test episodes, with its bootstrap 95% interval, the share of them "
            "that landed (the env's success flag) and their mean length in steps.",
            markdown_table(
                [
                    "experiment",
                    "seed",
                    "solved at episode",
                    "at frame",
                    "confirmed",
                    "test mean return [95%]",
                    "test landed",
                    "test mean length",
                    "training episodes",
                    "frames",
                ],
                rows,
            ),  # fmt: skip
            "\n".join(lines),
        ]
    )
    print(body)
    if not args.no_write:
        names = "" if section == "lab" else " --experiments " + " ".join(args.experiments)
        command = f".venv/bin/python -m bench.lab --seeds {args.seeds}{names}"
        groups = [
            records.group(n, [results[n, seed] for seed in range(args.seeds)], GOAL)
            for n in args.experiments
        ]
        records.write(section, command, groups)
        write_section(section, body, command=command)


if __name__ == "__main__":
    main()
