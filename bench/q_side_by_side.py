"""PQN, DQN and PPO side by side on the MuJoCo lander (land), in one run: ``lander_pqn``,
``lander_dqn`` and ``lander_ppo``, 5 seeds each, interleaved seed by seed (pqn, dqn, ppo on
seed 0, then on seed 1, ...) so that a change of the shared machine's speed falls on all three.
Each run is the real `rlpipe train experiment=NAME seed=S` as `make train` runs it (videos
included), under the evaluation protocol (rlpipe/run/protocol.py): the goal confirmed on fresh
episodes before a run stops, the delivered policy judged on 1000 test episodes no decision was
made on.

Per preset: the seeds meeting its own goal and the Q-learners' (>= 97% landed and mean >= 250),
the frames and seconds (the run's own clock, `goal/seconds`) to its confirmed goal, the whole
command's wall clock, and the test figures with rliable's IQM and stratified bootstrap 95%
intervals across seeds.

    .venv/bin/python -m bench.q_side_by_side [--seeds 5] [--jobs 1]

Run it alone (--jobs 1) for the seconds. Its runs are stored with bench.dqn_goals's
(bench/raw/dqn_goals: the same command per preset and seed), so that each of the two reuses the
other's runs of the same code. Writes bench/records/q_side_by_side.json and its section of
bench/results.md.
"""

from __future__ import annotations

import argparse
import statistics

from bench import records
from bench.common import RunStore, add_fresh_option, markdown_table, run_key, write_section
from bench.dqn_goals import RUNS as Q_GOALS
from bench.dqn_goals import timed
from bench.pg_learning import GOALS as PG_GOALS

SECTION = "q_side_by_side"
GOALS = {
    "lander_pqn": Q_GOALS["lander_pqn"],
    "lander_dqn": Q_GOALS["lander_dqn"],
    "lander_ppo": PG_GOALS["lander_ppo"],
}
"""Each preset's own goal (its config's stop rule asks for the same)."""


def _bar(goal: dict) -> dict:
    """A goal's per-run bar (its median wall clock is a figure across seeds, not of a run)."""
    return {k: v for k, v in goal.items() if k != "minutes"}


COMMON = _bar(Q_GOALS["lander_pqn"])
"""The Q-learners' bar, applied to all three for a like-for-like count."""


def _median_range(values: list[float], fmt: str) -> str:
    if not values:
        return "-"
    return f"{statistics.median(values):{fmt}} ({min(values):{fmt}} to {max(values):{fmt}})"


def summary_rows(groups: list[dict]) -> tuple[list[str], list[list]]:
    """One row per preset: goals met, frames and seconds to the confirmed goal, test IQMs."""
    from rlpipe.analysis.seeds import iqm_interval

    header = [
        "preset",
        "own goal met",
        "97% and 250 met",
        "confirmed",
        "frames to goal, median (range)",
        "seconds to goal, median (range)",
        "wall min, median (range)",
        "test landed, IQM [95%]",
        "test mean return, IQM [95%]",
    ]
    rows = []
    for group in groups:
        runs, goal = group["runs"], group["goal"]
        confirmed = [r for r in runs if "goal/frames" in r]
        success = iqm_interval([r["eval/success_rate"] for r in runs])
        ret = iqm_interval([r["eval/mean_return"] for r in runs])
        rows.append(
            [
                group["experiment"],
                f"{sum(records.meets(r, goal) for r in runs)} of {len(runs)} "
                f"({records.describe(_bar(goal))})",
                f"{sum(records.meets(r, COMMON) for r in runs)} of {len(runs)}",
                f"{len(confirmed)} of {len(runs)}",
                _median_range([r["goal/frames"] / 1e3 for r in confirmed], ",.0f") + " k",
                _median_range([r["goal/seconds"] for r in confirmed], ".0f"),
                _median_range([r["bench/wall_s"] / 60 for r in runs], ".1f"),
                "{:.1%} [{:.1%}, {:.1%}]".format(*success),
                "{:.1f} [{:.1f}, {:.1f}]".format(*ret),
            ]
        )
    return header, rows


def seed_rows(groups: list[dict]) -> tuple[list[str], list[list]]:
    """Every run: its test figures with their per-run intervals and its times."""
    header = ["preset", "seed", "test landed [Wilson 95%]", "test mean return [95%]"]
    header += ["goal confirmed at", "seconds to goal", "wall min", "load before / after"]
    rows = []
    for group in groups:
        for r in group["runs"]:
            rows.append(
                [
                    group["experiment"],
                    r["seed"],
                    f"{r['eval/success_rate']:.1%} [{r['eval/success_rate_low']:.1%}, "
                    f"{r['eval/success_rate_high']:.1%}]",
                    f"{r['eval/mean_return']:.1f} [{r['eval/mean_return_low']:.1f}, "
                    f"{r['eval/mean_return_high']:.1f}]",
                    f"{int(r['goal/frames']):,}" if "goal/frames" in r else "not confirmed",
                    f"{r['goal/seconds']:.0f}" if "goal/seconds" in r else "-",
                    f"{r['bench/wall_s'] / 60:.1f}",
                    "{:.1f} / {:.1f}".format(*r["bench/load"]),
                ]
            )
    return header, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time (each uses a core)")
    parser.add_argument("--no-write", action="store_true", help="leave results.md as it is")
    add_fresh_option(parser, "dqn_goals")
    args = parser.parse_args()
    command = f".venv/bin/python -m bench.q_side_by_side --seeds {args.seeds} --jobs {args.jobs}"
    store = RunStore("dqn_goals", fresh=args.fresh)  # the same runs as bench.dqn_goals
    jobs = {  # seed by seed: the three presets take turns
        run_key(name, seed): (timed, name, seed) for seed in range(args.seeds) for name in GOALS
    }
    stored = store.run_many(jobs, workers=args.jobs)
    groups = [
        records.group(name, [stored[run_key(name, s)] for s in range(args.seeds)], goal)
        for name, goal in GOALS.items()
    ]
    lines = [
        "The three learners of the MuJoCo lander's `land` task on the same seeds, one run at a "
        "time, taking turns seed by seed. Each run is `rlpipe train experiment=NAME seed=S` as "
        "`make train` runs it (videos included) and stops once its own goal is confirmed on "
        "fresh episodes. Test: the delivered policy on 1000 test episodes. Seconds to goal: "
        "the run's own clock at the confirmation; wall min: the command from start to end.",
        "",
        markdown_table(*summary_rows(groups)),
        "",
        markdown_table(*seed_rows(groups)),
        "",
    ]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        records.write(SECTION, command, groups)
        write_section(SECTION, body, command=command)


if __name__ == "__main__":
    main()
