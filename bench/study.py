"""A lever study: one preset under named variants (each a list of overrides) over tuning seeds,
each run the real `rlpipe train experiment=NAME seed=S OVERRIDES` judged on its delivered
policy's test episodes (summary.json), with rliable's IQM and its stratified bootstrap interval
across seeds per variant, so that a lever is kept or dropped on figures, not on one run.

    .venv/bin/python -m bench.study lander_pqn [--seeds 5] [--first-seed 100] [--jobs 1]
        [--variant NAME:KEY=VALUE ...] [--section NAME]

Tuning seeds start at 100: seeds 0 to 9 are the benchmarks' (bench.dqn_goals judges on them).
Each variant's runs are the preset's own (videos off, W&B off) plus its overrides; ``base``, the
preset as it is, is always one of them. Runs are stored in bench/raw/SECTION (a rerun reuses
those of the same code). Writes bench/records/SECTION.json and the section in results.md.
"""

from __future__ import annotations

import argparse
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

QUIET = ("eval.video_episodes=0",)
"""What every study run sets: no videos (a study compares learning; its seconds are the run's
own clock without them)."""


def variants(items: list[str]) -> dict[str, list[str]]:
    """``--variant`` items (NAME:KEY=VALUE, repeatable per NAME) as {name: overrides}, ``base``
    first; exits with one line on a malformed item."""
    out: dict[str, list[str]] = {"base": []}
    for item in items:
        name, sep, override = item.partition(":")
        if not name or not sep or "=" not in override or name == "base":
            raise SystemExit(f"--variant {item!r}: expected NAME:KEY=VALUE, NAME not 'base'")
        out.setdefault(name, []).append(override)
    return out


def row(name: str, overrides: list[str], runs: list[dict]) -> list[object]:
    from rlpipe.analysis.seeds import iqm_interval

    def iqm(key: str, scale: float, unit: str) -> str:
        values = [run[key] * scale for run in runs if key in run]
        if len(values) < len(runs):
            return "-"
        mid, low, high = iqm_interval(values)
        return f"{mid:.1f}{unit} [{low:.1f}{unit}, {high:.1f}{unit}]"

    confirmed = sum("goal/frames" in run for run in runs)
    frames = statistics.median(run["train/frames"] for run in runs)
    seconds = statistics.median(run["time/total_s"] for run in runs)
    per_seed = ", ".join(
        f"{run['eval/success_rate']:.1%}" if "eval/success_rate" in run else "-" for run in runs
    )
    return [
        f"`{name}`",
        " ".join(f"`{o}`" for o in overrides) or "(the preset)",
        f"{confirmed} of {len(runs)}",
        iqm("eval/success_rate", 100.0, "%"),
        per_seed,
        iqm("eval/mean_return", 1.0, ""),
        f"{frames:,.0f}",
        f"{seconds:.0f}",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("experiment")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--first-seed", type=int, default=100)
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time (each uses a core)")
    parser.add_argument("--variant", action="append", default=[], metavar="NAME:KEY=VALUE")
    parser.add_argument("--section", default=None, help="default: study_EXPERIMENT")
    parser.add_argument("--no-write", action="store_true", help="leave results.md as it is")
    parser.add_argument("--note", default="", help="a sentence the section adds (how it ran)")
    add_fresh_option(parser, "study_EXPERIMENT")
    args = parser.parse_args()
    if args.first_seed < 10:
        raise SystemExit(f"--first-seed {args.first_seed}: seeds 0 to 9 judge; tune from 10 on")
    section = args.section or f"study_{args.experiment}"
    named = variants(args.variant)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    store = RunStore(section, fresh=args.fresh)
    jobs = {}
    for seed in seeds:  # interleaved: every variant's seed s before any seed s + 1
        for overrides in named.values():
            extra = (*QUIET, *overrides)
            key = run_key(args.experiment, seed, extra)
            jobs[key] = (_run, args.experiment, seed, extra)
    done = store.run_many(jobs, workers=args.jobs)
    groups, rows = [], []
    for name, overrides in named.items():
        extra = (*QUIET, *overrides)
        runs = [done[run_key(args.experiment, seed, extra)] for seed in seeds]
        groups.append(records.group(args.experiment, runs, overrides=[*QUIET, *overrides]))
        rows.append(row(name, overrides, runs))
    header = [
        "variant",
        "overrides",
        "goal confirmed",
        "test success IQM [95%]",
        "test success per seed",
        "test return IQM [95%]",
        "median frames",
        "median s",
    ]
    command = f".venv/bin/python -m bench.study {args.experiment} --seeds {args.seeds}"
    command += f" --first-seed {args.first_seed} --jobs {args.jobs}"
    command += "".join(f" --variant {item}" for item in args.variant)
    command += f" --note {args.note!r}" if args.note else ""
    loads = [load for group in groups for run in group["runs"] for load in _loads(run)]
    body = markdown_table(header, rows) + (
        f"\n\n`{args.experiment}` on tuning seeds {seeds[0]} to {seeds[-1]} (never the "
        "benchmarks' 0 to 9), each run with its videos off; test: the delivered policy on the "
        "preset's test episodes (summary.json), IQM across seeds with rliable's stratified "
        f"bootstrap 95% interval. {args.jobs} run(s) at a time, load average {min(loads):.1f} "
        f"to {max(loads):.1f} around the runs: seconds are the run's own clock "
        "(`time/total_s`), comparable only between runs of one study. "
        f"{args.note}".rstrip()
        + "\n"
    )
    print(body)
    if not args.no_write:
        records.write(section, command, groups)
        write_section(section, body, command=command)


def _loads(run: dict) -> list[float]:
    return [run[k] for k in ("load/before", "load/after") if k in run]


def _run(experiment: str, seed: int, extra: tuple[str, ...]) -> dict:
    summary = run_experiment(experiment, seed, extra)
    summary["seed"] = seed
    return summary


if __name__ == "__main__":
    main()
