"""The policy-gradient presets against their goals over 5 seeds, under the evaluation protocol
(rlpipe/run/protocol.py): REINFORCE on the Cartoon Walker and on CartPole-v1, PPO on the MuJoCo
lander (and, optionally, A2C and continuous-throttle PPO on it).

Each run is the real `rlpipe train experiment=NAME seed=S` (W&B and videos off), judged on its
delivered policy (the confirmed checkpoint, else the best by validation, else the newest) over
its test episodes (summary.json's eval/*, episodes no decision was made on), with Wilson
(success) and bootstrap (mean return) 95% intervals per seed and rliable's IQM with its
stratified bootstrap 95% interval across seeds. A goal is "confirmed" during training when the
policy met it on fresh held-out episodes (goal/frames); the verdict is on the test episodes.

Goals, the presets' own:

- ``walker_reinforce``: mean return >= 95% of policy iteration's (eval.goal_fraction; the
  reference is summary.json's reference/policy_iteration_return).
- ``cartpole_reinforce``: mean of the last 100 training episodes >= 450 (the lab's "solved",
  solved/frames), confirmed by the greedy policy on held-out episodes; on test: mean >= 450.
- ``lander_ppo``, ``lander_a2c``, ``lander_ppo_continuous``: mean return >= 200 and >= 95%
  landed.

The seeds run interleaved (seed 0 of every experiment, then seed 1, ...) so that the machine's
load falls on all alike; the 1-minute load average before / after each run is in the table.

    .venv/bin/python -m bench.pg_learning [--seeds 5] [--experiments NAME ...] [--with-a2c]
        [--with-continuous] [--override NAME:KEY=VALUE ...] [--section NAME] [--no-write]

Writes the runs' summaries into bench/records/SECTION.json (SECTION: policy_gradients, or
``--section``'s; the experiments it ran replace theirs, the others stay) and the section of
bench/results.md from that record.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import sys
import time

from bench import records
from bench.common import (
    RunStore,
    add_fresh_option,
    add_override_option,
    describe_overrides,
    markdown_table,
    parse_overrides,
    run_experiment,
    run_key,
    write_section,
)

LANDER = {"return": 200.0, "success": 0.95}
GOALS = {
    "walker_reinforce": {"fraction": 0.95},
    "cartpole_reinforce": {"return": 450.0, "solved": True},
    "lander_ppo": LANDER,
    "lander_a2c": LANDER,
    "lander_ppo_continuous": LANDER,
}
"""Experiment -> its preset's goal on the test episodes: a mean return (or a fraction of policy
iteration's), a success rate; "solved": the preset asks for it over the last 100 training
episodes (eval.goal_on=train_last_100)."""
DEFAULT = ("walker_reinforce", "cartpole_reinforce", "lander_ppo")
OPTIONAL = {"with_a2c": "lander_a2c", "with_continuous": "lander_ppo_continuous"}


def parse_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 of every experiment")
    parser.add_argument(
        "--experiments",
        nargs="*",
        choices=list(GOALS),
        default=list(DEFAULT),
        metavar="NAME",
        help=f"of {', '.join(GOALS)} (default: {', '.join(DEFAULT)})",
    )
    parser.add_argument("--with-a2c", action="store_true", help="also lander_a2c")
    parser.add_argument("--with-continuous", action="store_true", help="also lander_ppo_continuous")
    add_override_option(parser, "lander_ppo:collector.total_frames=65536")
    parser.add_argument(
        "--no-write",
        action="store_true",
        help="print the section; leave results.md and the record as they are",
    )
    parser.add_argument(
        "--section",
        default="policy_gradients",
        metavar="NAME",
        help="the results.md section to write (default policy_gradients; another name keeps "
        "that one, e.g. a study of one preset's variants) and its record",
    )
    add_fresh_option(parser, "pg_learning")
    args = parser.parse_args()
    if not re.fullmatch(r"[a-z][a-z0-9_]*", args.section):
        parser.error(f"--section {args.section!r}: lower-case letters, digits and _")
    if args.seeds < 1:
        parser.error("--seeds: at least 1")
    return args


def timed(experiment: str, seed: int, extra: list[str]) -> dict:
    """One run of the preset; its summary.json with the command's wall clock and the load."""
    before = os.getloadavg()[0]
    start = time.perf_counter()
    summary = run_experiment(experiment, seed, ("eval.video_episodes=0", *extra))
    summary["bench/wall_s"] = time.perf_counter() - start
    summary["bench/load"] = (before, os.getloadavg()[0])
    summary["seed"] = seed
    return summary


meets = records.meets


def wanted(goal: dict) -> str:
    text = (
        f"mean return >= {goal['fraction']:.0%} of policy iteration's"
        if "fraction" in goal
        else f"mean return >= {goal['return']:g}"
    )
    return text + (f" and >= {goal['success']:.0%} success" if "success" in goal else "")


def _frames(summary: dict, key: str, missing: str) -> str:
    return f"{int(summary[key]):,}" if key in summary else missing


def row(seed: int, s: dict, goal: dict, success: bool) -> list:
    cells = [seed]
    if success:
        cells.append(
            f"{s['eval/success_rate']:.1%} [{s['eval/success_rate_low']:.1%}, "
            f"{s['eval/success_rate_high']:.1%}]"
        )
    cells.append(
        f"{s['eval/mean_return']:.1f} [{s['eval/mean_return_low']:.1f}, "
        f"{s['eval/mean_return_high']:.1f}]"
    )
    if "fraction" in goal:
        cells.append(f"{s['reference/policy_iteration_return']:.1f}")
    if goal.get("solved"):
        cells += [
            _frames(s, "solved/frames", "not reached"),
            f"{s['train/return_last_100']:.1f}" if "train/return_last_100" in s else "-",
        ]
    before, after = s["bench/load"]
    return [
        *cells,
        "yes" if meets(s, goal) else "no",
        _frames(s, "goal/frames", "not confirmed"),
        f"{s['delivered/kind']} ({int(s['delivered/frames']):,})",
        f"{int(s['train/frames']):,}",
        f"{s['bench/wall_s'] / 60:.1f}",
        f"{before:.1f} / {after:.1f}",
    ]


def section(experiment: str, summaries: list[dict]) -> list[str]:
    from rlpipe.analysis.seeds import iqm_interval

    goal, n = GOALS[experiment], len(summaries)
    success = all("eval/success_rate" in s for s in summaries)  # where the env defines it
    header = ["seed"]
    if success:
        header.append("test success [Wilson 95%]")
    header.append("test mean return [95%]")
    if "fraction" in goal:
        header.append("policy iteration's return")
    if goal.get("solved"):
        header += [f"last 100 >= {goal['return']:g} at", "last 100 at the end"]
    header += ["meets goal", "goal confirmed at", "delivered", "frames", "wall min"]
    header.append("load before / after")
    rows = [row(seed, s, goal, success) for seed, s in enumerate(summaries)]
    episodes = sorted({int(s["eval/episodes"]) for s in summaries})
    lines = [
        f"### {experiment}",
        "",
        f"Goal: {wanted(goal)}, on the delivered policy's "
        f"{' / '.join(map(str, episodes))} test episodes"
        + (
            "; the preset asks for it over the last 100 training episodes and confirms it on "
            "held-out greedy episodes"
            if goal.get("solved")
            else ""
        )
        + ".",
        "",
        markdown_table(header, rows),
        "",
    ]
    figures = [("eval/mean_return", ".1f", "mean return")]
    if success:
        figures.insert(0, ("eval/success_rate", ".1%", "success"))
    for key, fmt, name in figures:
        iqm, low, high = iqm_interval([s[key] for s in summaries])
        lines.append(f"- Test {name} across seeds: IQM {iqm:{fmt}} [{low:{fmt}}, {high:{fmt}}]")
    confirmed = sum("goal/frames" in s for s in summaries)
    lines.append(f"- Goal confirmed during training on {confirmed} of {n} seeds")
    met = sum(meets(s, goal) for s in summaries)
    lines.append(
        f"- Goal {wanted(goal)} on {n} of {n} seeds: met on {met} "
        f"({'met' if met == n else 'NOT met'})"
    )
    return [*lines, ""]


def main() -> None:
    args = parse_args()
    names = list(dict.fromkeys(args.experiments))  # in order, once each
    names += [name for flag, name in OPTIONAL.items() if getattr(args, flag) and name not in names]
    extra = parse_overrides(args.override, list(GOALS))
    start, runs = time.perf_counter(), {name: [] for name in names}
    store = RunStore("pg_learning", fresh=args.fresh)
    jobs = {  # interleaved: seed 0 of each, then seed 1, ...
        run_key(name, seed, extra[name]): (timed, name, seed, extra[name])
        for seed in range(args.seeds)
        for name in names
    }
    for (_, name, _, _), record in zip(jobs.values(), store.run_many(jobs).values()):
        runs[name].append(record)
    budgets = describe_overrides(extra)
    lines = [
        f"Seeds 0 to {args.seeds - 1} of every experiment, interleaved (seed 0 of each, then "
        f"seed 1, ...), one run at a time; {budgets}. Whole benchmark "
        f"{(time.perf_counter() - start) / 60:.1f} min on {os.cpu_count()} cores (one run keeps "
        "one busy; a load average above that means other work took part of the CPU and the wall "
        "clocks are inflated). Test: the delivered policy (the confirmed checkpoint, else the "
        "best by validation, else the newest) on its test episodes, used for no decision. "
        "Goal confirmed at: the frames at which the goal was met on fresh held-out episodes "
        "during training. Success (lander): landed, at rest with both feet between the flags. "
        "Wall min: the `rlpipe train` command from start to end.",
        "",
    ]
    if any(o.startswith("eval.goal") for o in sum(extra.values(), [])):
        lines[0] += (
            " An override changed a run's goal: it confirmed that goal, the verdicts are the "
            "preset's."
        )
    groups = [records.group(name, runs[name], GOALS[name], extra[name]) for name in names]
    command = shlex.join([".venv/bin/python", "-m", "bench.pg_learning", *sys.argv[1:]])
    if not args.no_write:  # the section shows every experiment its record holds
        groups = records.write(args.section, command, groups)["groups"]
    for group in sorted(groups, key=lambda g: list(GOALS).index(g["experiment"])):
        lines += section(group["experiment"], group["runs"])
        if "measured" in group:
            lines[-1:-1] = [
                f"- Measured {group['measured']} (git {group['revision']}), `{group['command']}`"
            ]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section(args.section, body, command=command)


if __name__ == "__main__":
    main()
