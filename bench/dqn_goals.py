"""The DQN presets against their goals over 5 seeds, under the evaluation protocol (rlpipe/run/
protocol.py): each run is the real `rlpipe train experiment=NAME seed=S`, judged on its
delivered policy over 1000 test episodes (the final evaluation in summary.json), with Wilson
and bootstrap 95% intervals per seed and rliable's IQM with its stratified bootstrap interval
across seeds.

- ``lander_dqn`` (`make train`): lands >= 97% with mean return >= 250 on 5 of 5 seeds, median
  wall clock of the whole run (the command, start to end, videos included) <= 4 minutes.
- ``paper_direct_landing_tuned``, ``paper_stable_control_tuned``: >= 97% success on 5 of 5.
- ``lander_pqn``: lands >= 97% with mean return >= 250 on 5 of 5 seeds, median wall clock
  <= 1.5 minutes.

    .venv/bin/python -m bench.dqn_goals [--seeds 5] [--jobs 1] [--experiments NAME ...]

Run it alone (--jobs 1) for the wall-clock figures. Writes bench/records/dqn_goals.json (the
runs of the experiments it ran replace theirs; the others stay) and its section of
bench/results.md from that record.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from bench import records
from bench.common import (
    RunStore,
    add_fresh_option,
    markdown_table,
    run_experiment,
    run_key,
    write_section,
)

RUNS = {
    "lander_dqn": {"success": 0.97, "return": 250.0, "minutes": 4.0},
    "paper_direct_landing_tuned": {"success": 0.97},
    "paper_stable_control_tuned": {"success": 0.97},
    "lander_pqn": {"success": 0.97, "return": 250.0, "minutes": 1.5},
}
"""Experiment -> its goal on the test episodes (and the median wall clock, in minutes)."""


def timed(experiment: str, seed: int) -> dict:
    """One run as `make train` runs it (videos included); its summary.json with the command's
    wall clock and the load average before and after."""
    before = os.getloadavg()[0]
    start = time.perf_counter()
    summary = run_experiment(experiment, seed)
    summary["bench/wall_s"] = time.perf_counter() - start
    summary["bench/load"] = (before, os.getloadavg()[0])
    summary["seed"] = seed
    return summary


def section(experiment: str, summaries: list[dict]) -> list[str]:
    from rlpipe.analysis.seeds import iqm_interval

    goal = RUNS[experiment]
    rows = []
    for seed, s in enumerate(summaries):
        goal_at = f"{int(s['goal/frames']):,}" if "goal/frames" in s else "not confirmed"
        rows.append(
            [
                seed,
                f"{s['eval/success_rate']:.1%} [{s['eval/success_rate_low']:.1%}, "
                f"{s['eval/success_rate_high']:.1%}]",
                f"{s['eval/mean_return']:.1f} [{s['eval/mean_return_low']:.1f}, "
                f"{s['eval/mean_return_high']:.1f}]",
                "yes" if records.meets(s, goal) else "no",
                goal_at,
                f"{s['delivered/kind']} ({int(s['delivered/frames']):,})",
                f"{int(s['train/frames']):,}",
                f"{s['bench/wall_s'] / 60:.1f}",
                "{:.1f} / {:.1f}".format(*s["bench/load"]) if "bench/load" in s else "-",
            ]
        )
    header = ["seed", "test success [Wilson 95%]", "test mean return [95%]", "meets goal"]
    header += ["goal confirmed at", "delivered", "frames", "wall min", "load before / after"]
    met = sum(records.meets(s, goal) for s in summaries)
    lines = [f"### {experiment}", "", markdown_table(header, rows), ""]
    for key, fmt, name in (
        ("eval/success_rate", ".1%", "success"),
        ("eval/mean_return", ".1f", "mean return"),
    ):
        iqm, low, high = iqm_interval([s[key] for s in summaries])
        lines.append(f"- Test {name} across seeds: IQM {iqm:{fmt}} [{low:{fmt}}, {high:{fmt}}]")
    wanted = f">= {goal['success']:.0%} success" + (
        f" and mean return >= {goal['return']:g}" if "return" in goal else ""
    )
    lines.append(
        f"- Goal {wanted} on {len(summaries)} of {len(summaries)} seeds: met on {met} "
        f"({'met' if met == len(summaries) else 'NOT met'})"
    )
    if "minutes" in goal:
        median = statistics.median(s["bench/wall_s"] for s in summaries) / 60
        verdict = "met" if median <= goal["minutes"] else "NOT met"
        lines.append(
            f"- Median wall clock of the whole run {median:.1f} min (goal <= "
            f"{goal['minutes']:g}): {verdict}"
        )
    return [*lines, ""]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--experiments", nargs="*", choices=list(RUNS), default=list(RUNS))
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time (each uses a core)")
    parser.add_argument("--no-write", action="store_true", help="leave results.md as it is")
    add_fresh_option(parser, "dqn_goals")
    parser.add_argument(
        "--render",
        action="store_true",
        help="run nothing: rewrite the section from bench/records/dqn_goals.json as it is",
    )
    args = parser.parse_args()
    lines = [
        "One run at a time per experiment and seed; each group says when, on which code and with "
        "which command it was measured, and each run its load average before and after (2 "
        "cores: one run keeps one busy). Test: the delivered policy (the confirmed checkpoint, "
        "else the best by validation, else the newest) on 1000 test episodes no decision was "
        "made on. Success: land, at rest with both feet between the flags; direct landing, the "
        "paper's soft touchdown at the first contact; stable control, inside the scene, upright "
        "and slow to the time limit. Wall min: the `rlpipe train` command from start to end.",
        "",
    ]
    chosen = (
        "" if args.experiments == list(RUNS) else " --experiments " + " ".join(args.experiments)
    )
    command = f".venv/bin/python -m bench.dqn_goals --seeds {args.seeds} --jobs {args.jobs}"
    if args.render:
        record = records.read(records.path("dqn_goals"))
        groups, command = record["groups"], record["command"]
    else:
        jobs = [(name, seed) for name in args.experiments for seed in range(args.seeds)]
        store = RunStore("dqn_goals", fresh=args.fresh)
        jobs_of = {run_key(n, s): (timed, n, s) for n, s in jobs}
        stored = store.run_many(jobs_of, workers=args.jobs)
        groups = [
            records.group(
                name, [stored[run_key(name, seed)] for seed in range(args.seeds)], RUNS[name]
            )
            for name in args.experiments
        ]
        command += chosen
        if not args.no_write:  # the section shows every experiment the record holds
            groups = records.write("dqn_goals", command, groups)["groups"]
    for group in sorted(groups, key=lambda g: list(RUNS).index(g["experiment"])):
        lines += section(group["experiment"], group["runs"])
        if "measured" in group:
            lines[-1:-1] = [
                f"- Measured {group['measured']} (git {group['revision']}), `{group['command']}`"
            ]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section("dqn_goals", body, command=command)


if __name__ == "__main__":
    main()
