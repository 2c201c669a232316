"""The results at a glance, from the benchmark records alone (bench/records/*.json, the format in
bench/records.py): one row per learning preset with a goal, giving the goal, the seeds that met
it, the interquartile mean of the delivered policies' test figures with its 95% stratified
bootstrap interval, the median wall clock and where and when it was measured. It writes the
table into README.md and atop bench/results.md, between their "results" marks.

    .venv/bin/python -m bench.summary            # rewrite both tables
    .venv/bin/python -m bench.summary --check    # exit 1 if either differs from what it would write
"""

from __future__ import annotations

import argparse
import functools
import re
import statistics
import sys
from pathlib import Path

from bench import records
from rlpipe.run.fileio import write_text

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
RESULTS = ROOT / "bench" / "results.md"
BEGIN, END = "<!-- begin results (python -m bench.summary) -->", "<!-- end results -->"

GLANCE = {  # preset -> section (and the overrides of the runs it shows, if any)
    "lander_dqn": "dqn_goals",
    "lander_pqn": "dqn_goals",
    "lunarlander_box2d_dqn": (
        "dqn_vs_sb3",
        "collector.total_frames=300000",
        "eval.stop_at_goal=false",
    ),
    "lander_ng_lab": "lab",
    "lunarlander_box2d_ng_lab": "lab",
    "paper_direct_landing_tuned": "dqn_goals",
    "paper_stable_control_tuned": "dqn_goals",
    "walker_reinforce": "policy_gradients",
    "cartpole_reinforce": "policy_gradients",
    "lander_ppo": "policy_gradients",
    "lander_ppo_continuous": "policy_gradients",
    "lander_a2c": "a2c_preset",
    "walker_mujoco_reinforce": "walker_learning",
    "walker_mujoco_ppo_continuous": "walker_learning",
}
"""Preset -> the section whose record holds its figures as the preset ships, and the overrides
its runs set, where they set any (the row names them)."""


def _where(experiment: str) -> tuple[str, tuple[str, ...]]:
    entry = GLANCE[experiment]
    return (entry, ()) if isinstance(entry, str) else (entry[0], tuple(entry[1:]))


RERUN = {
    "dqn_goals": "dqn_goals",
    "dqn_vs_sb3": "dqn_vs_sb3",
    "lab": "lab",
    "policy_gradients": "pg_learning",
    "a2c_preset": "pg_learning --experiments lander_a2c --section a2c_preset",
    "walker_learning": "walker_learning",
}
"""Section -> the benchmark (and arguments) that writes its record."""


def _short_machine(text: str) -> str:
    cpu = text.split(",")[0]
    for name in ("AMD EPYC", "Xeon", "Apple", "ARM"):
        if name in cpu:
            return "Intel Xeon" if name == "Xeon" else name
    return cpu


@functools.cache
def _iqm(values: tuple[float, ...], percent: bool) -> str:
    from rlpipe.analysis.seeds import iqm_interval

    point, low, high = iqm_interval(values)
    if percent:
        return f"{point:.1%} [{low:.1%}, {high:.1%}]"
    return f"{point:.1f} [{low:.1f}, {high:.1f}]"


def row(experiment: str, found: dict | None, prefix: str) -> list[str]:
    """One table row; ``found`` is (record, group) or None; ``prefix`` leads to the repository's
    root from the file the table goes into."""
    name = f"[`{experiment}`]({prefix}configs/experiment/{experiment}.yaml)"
    section, overrides = _where(experiment)
    if overrides:
        name += " (" + " ".join(f"`{o}`" for o in overrides) + ")"
    if found is None:
        rerun = f"`python -m bench.{RERUN[section]}`"
        return [name, "-", "no record", "-", "-", f"not measured ({rerun})", "-"]
    record, group = found
    goal, runs = group["goal"], group["runs"]
    met = sum(records.meets(run, goal) for run in runs)
    if "success" in goal and all("eval/success_rate" in r for r in runs):
        figure = _iqm(tuple(r["eval/success_rate"] for r in runs), percent=True) + " landed, "
    else:
        figure = ""
    figure += "return " + _iqm(tuple(r["eval/mean_return"] for r in runs), percent=False)
    walls = [w for w in map(records.wall_seconds, runs) if w is not None]
    median = statistics.median(walls) / 60 if walls else None
    in_time = "minutes" not in goal or (median is not None and median <= goal["minutes"])
    verdict = "met" if met == len(runs) and in_time else "NOT met"
    link = f"[{record['section']}]({prefix}bench/results.md#{record['section']})"
    where = f"{_short_machine(group['machine'])}, {group['measured'][:10]}, {link}"
    return [
        name,
        records.describe(goal),
        f"{met} of {len(runs)}",
        figure,
        f"{median:.1f} min" if median is not None else "-",
        where,
        verdict,
    ]


def table(prefix: str, folder: Path | None = None) -> str:
    found: dict[str, tuple[dict, dict]] = {}
    for record in records.read_all(folder or records.FOLDER):
        for group in record["groups"]:
            experiment = group["experiment"]
            if experiment in GLANCE and _where(experiment) == (
                record["section"],
                tuple(group["overrides"]),
            ):
                found[experiment] = (record, group)
    header = ["preset", "goal", "seeds met", "test IQM [95%]", "median wall", "measured", "verdict"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for experiment in GLANCE:
        lines.append("| " + " | ".join(row(experiment, found.get(experiment), prefix)) + " |")
    return "\n".join(lines)


def block(prefix: str, folder: Path | None = None) -> str:
    return f"{BEGIN}\n{table(prefix, folder)}\n{END}"


def replaced(text: str, new_block: str, where: Path) -> str:
    pattern = re.compile(re.escape(BEGIN) + r".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        raise ValueError(f"{where}: no results marks ({BEGIN} ... {END})")
    return pattern.sub(lambda _: new_block, text, count=1)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--check",
        action="store_true",
        help="write nothing; exit 1 if README.md or bench/results.md differs from the records",
    )
    args = parser.parse_args(argv)
    try:
        targets = {README: block(""), RESULTS: block("../")}
        new = {p: replaced(p.read_text(), b, p) for p, b in targets.items()}
    except ValueError as err:
        print(f"bench.summary: {err}", file=sys.stderr)
        return 2
    stale = [p for p, text in new.items() if p.read_text() != text]
    if args.check:
        for p in stale:
            print(
                f"bench.summary: {p.name} differs from the records; run `python -m bench.summary`",
                file=sys.stderr,
            )
        return 1 if stale else 0
    for p in stale:
        write_text(p, new[p])
        print(f"bench.summary: wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
