"""The policy-gradient learning goals, measured: REINFORCE on the Cartoon Walker and on
CartPole-v1, PPO (and A2C, PPO continuous) on the MuJoCo lander, beside lander_dqn's figure.

Each run is the experiment preset as a user runs it (`rlpipe train experiment=NAME seed=S`);
figures come from its summary.json: goal/frames, goal/episodes, goal/train_seconds (training wall
clock, evaluations left out), goal/seconds (with them), the final greedy evaluation. The machine
may be shared: the 1-minute load average before and after each run is in the table (above 2 on
these 2 cores, other processes took part of the CPU and the seconds are inflated).

lander_dqn is not rerun: its figure is read from the dqn_vs_sb3 section of bench/results.md.

    .venv/bin/python -m bench.pg_learning [--walker-seeds 5] [--cartpole-seeds 3]
        [--lander-seeds 1] [--skip-lander] [--with-a2c] [--with-continuous]

(--lander-seeds counts lander_ppo's seeds; A2C and continuous PPO run seed 0.)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys

from bench.common import RESULTS, markdown_table, run_experiment, write_section

GOALS = {
    "walker_reinforce": "greedy mean >= 95% of policy iteration's (10 episodes of 100 steps)",
    "cartpole_reinforce": "mean of the last 100 training episodes >= 450",
    "lander_ppo": "greedy mean >= 200 over 100 episodes",
    "lander_a2c": "greedy mean >= 200 over 100 episodes",
    "lander_ppo_continuous": "greedy mean >= 200 over 100 episodes",
}
DQN_ROW = "**rlpipe lander_dqn (MuJoCo) median**"


def _run(experiment: str, seed: int, extra: tuple[str, ...] = ()) -> dict:
    before = os.getloadavg()[0]
    summary = run_experiment(experiment, seed, extra)
    return {**summary, "seed": seed, "load": f"{before:.1f} / {os.getloadavg()[0]:.1f}"}


def _fmt(value, digits: int = 0) -> str:
    return "not reached" if value is None else f"{value:.{digits}f}"


def _row(experiment: str, s: dict) -> list:
    reference = s.get("reference/policy_iteration_return")
    beside = (
        f"PI {reference:.0f}"
        if reference is not None
        else f"last 100: {_fmt(s.get('train/return_last_100'), 1)}"
    )
    success = s.get("eval/success_rate")
    final = f"{s['eval/mean_return']:.1f} +- {s['eval/std_return']:.1f}"
    return [
        experiment,
        s["seed"],
        _fmt(s.get("goal/frames")),
        _fmt(s.get("goal/episodes")) if "goal/frames" in s else "not reached",
        _fmt(s.get("goal/train_seconds"), 1),
        _fmt(s.get("goal/seconds"), 1),
        f"{s['time/total_s']:.1f}",
        final + ("" if success is None else f" ({success:.0%} landed)"),
        beside,
        s["load"],
    ]


def _median(runs: list[dict], key: str):
    values = [r.get(key) for r in runs]
    return statistics.median(values) if None not in values else None


def dqn_figure() -> str:
    """lander_dqn's median frames and training seconds to 200, as results.md has them."""
    text = RESULTS.read_text() if RESULTS.exists() else ""
    for line in text.splitlines():
        if line.startswith(f"| {DQN_ROW}"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            return f"{cells[2]} frames and {cells[3]} s of training to 200 (median, dqn_vs_sb3)"
    return "not in bench/results.md (the dqn_vs_sb3 section has not been measured here)"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--walker-seeds", type=int, default=5)
    parser.add_argument("--cartpole-seeds", type=int, default=3)
    parser.add_argument("--lander-seeds", type=int, default=1)
    parser.add_argument("--skip-lander", action="store_true")
    parser.add_argument("--with-a2c", action="store_true")
    parser.add_argument("--with-continuous", action="store_true")
    parser.add_argument(
        "--lander-override",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an override for the lander runs, e.g. eval.goal_success_rate=null (the issue's "
        "goal is the mean return alone; the presets also ask for 95%% landed)",
    )
    args = parser.parse_args()
    plan = {"walker_reinforce": args.walker_seeds, "cartpole_reinforce": args.cartpole_seeds}
    if not args.skip_lander:  # the goal is PPO's; A2C and continuous PPO: one seed, a figure
        plan["lander_ppo"] = args.lander_seeds
        if args.with_a2c:
            plan["lander_a2c"] = 1
        if args.with_continuous:
            plan["lander_ppo_continuous"] = 1
    lander = tuple(args.lander_override)
    runs = {
        name: [
            _run(name, seed, lander if name.startswith("lander") else ()) for seed in range(count)
        ]
        for name, count in plan.items()
    }
    table = [_row(name, s) for name, results in runs.items() for s in results]
    body = markdown_table(
        [
            "experiment",
            "seed",
            "frames to goal",
            "episodes to goal",
            "train s to goal",
            "total s to goal",
            "run s",
            "final greedy return",
            "beside",
            "load before / after",
        ],
        table,
    )
    lines = [f"- `{name}`: {GOALS[name]}" for name in runs]
    for name, results in runs.items():
        met = sum(r.get("goal/frames") is not None for r in results)
        frames, seconds = _median(results, "goal/frames"), _median(results, "goal/train_seconds")
        lines.append(
            f"- `{name}`: goal met by {met} of {len(results)} seeds; median "
            f"{_fmt(frames)} frames, {_fmt(seconds, 1)} s of training"
        )
    if "lander_ppo" in runs:
        lines.append(f"- `lander_dqn` for comparison: {dqn_figure()}")
    if lander:
        lines.append(f"- lander runs with the overrides `{' '.join(lander)}`")
    body = "Goals:\n\n" + "\n".join(lines) + "\n\n" + body
    RESULTS.with_name("pg_learning.json").write_text(json.dumps(runs, indent=1))
    command = " ".join([".venv/bin/python -m bench.pg_learning", *sys.argv[1:]])
    write_section("policy_gradients", body, command=command)
    print(body)


if __name__ == "__main__":
    main()
