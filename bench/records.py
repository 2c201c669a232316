"""The benchmarks' record format: every figure a benchmark measures is kept as JSON in
``bench/records/SECTION.json``, one file per results.md section, and `python -m bench.summary`
builds the README's results table and the summary atop bench/results.md from those files alone.

A record::

    {
      "format": 1,
      "section": "dqn_goals",                 # the results.md section of the same run
      "measured": "2026-12-20 18:05",         # local time the benchmark finished
      "machine": "AMD EPYC 7B13, 2 cores, 24 GiB, Python 3.11.7, torch 2.13.0+cpu",
      "revision": "58fa4a2",                  # git revision of the code that ran
      "command": ".venv/bin/python -m bench.dqn_goals --seeds 10",
      "groups": [                             # one per experiment (and settings) measured
        {
          "experiment": "lander_dqn",
          "measured": ..., "machine": ..., "revision": ..., "command": ...,  # this group's
          "overrides": [],                    # what the runs set on top of the preset
          "goal": {"success": 0.97, "return": 250.0, "minutes": 4.0},
          "runs": [{"seed": 0, "eval/mean_return": 276.4, ...}, ...]
        }
      ]
    }

The top-level time, machine, revision and command are those of the latest write; each group
carries its own (a benchmark run over some of a section's experiments keeps the others' groups).

A run is the run's own ``summary.json`` (the delivered policy on its test episodes under
``eval/*`` with ``_low``/``_high`` 95% intervals, ``goal/*`` when a goal was confirmed, ...)
plus what the benchmark measured around it: ``seed``, ``bench/wall_s`` (the `rlpipe train`
command, start to end), ``bench/load`` (1-minute load average before and after) and, where the
goal is not one of the keys below, ``bench/meets`` (the benchmark's own verdict for that run).

Every section's record also holds ``tables``: each markdown table of its results.md section as
``{"header": [...], "rows": [[...]]}`` (bench.common.write_section writes them), so that a
benchmark whose figures are not preset runs (env speed, the learner, soak, scaling) keeps them
as JSON as well.

A goal holds any of: ``return`` (test mean return >=), ``fraction`` (test mean return >= this
fraction of ``reference/policy_iteration_return``), ``success`` (test success rate >=),
``solved`` (the preset's training criterion was met: ``solved/episodes`` or ``goal/frames``),
``minutes`` (median wall clock <=, across the seeds) and ``text`` (how to say it, where the keys
do not).
"""

from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path

from bench.common import git_revision, machine
from rlpipe.run.fileio import write_text

FORMAT = 1
FOLDER = Path(__file__).with_name("records")
DROPPED = ("rows", "curve")
"""Per-run keys a record leaves out: the validation curves (results.md draws them; the
summary needs only the final figures)."""


def path(section: str) -> Path:
    return FOLDER / f"{section}.json"  # FOLDER read at each call (a test may point it elsewhere)


def group(experiment: str, runs: list[dict], goal: dict | None = None, overrides=()) -> dict:
    """One experiment's runs, in seed order (a run without a ``seed`` gets its position)."""
    kept = []
    for index, run in enumerate(runs):
        slim = {k: v for k, v in run.items() if k not in DROPPED}
        slim.setdefault("seed", index)
        kept.append(slim)
    return {
        "experiment": experiment,
        "overrides": list(overrides),
        "goal": dict(goal or {}),
        "runs": kept,
    }


def write(section: str, command: str, groups: list[dict]) -> dict:
    """Merge ``groups`` into ``bench/records/SECTION.json`` (atomically) and return the record.

    Each new group gets the time, machine, revision and command it was measured with; it
    replaces the stored group of the same experiment and overrides, and the other stored groups
    stay, so a benchmark run over some experiments keeps the figures of the others."""
    meta = _stamp(command)
    record = _stored(section)
    new = [{**g, **meta} for g in groups]
    keys = {_key(g) for g in new}
    record.update(meta, groups=[g for g in record["groups"] if _key(g) not in keys] + new)
    _save(record)  # its tables stay, until write_section rewrites them
    return record


def write_tables(section: str, command: str, tables: list[dict]) -> None:
    """The tables of a results.md section as its record's ``tables`` (so that a benchmark whose
    figures are not runs of a preset keeps them as JSON too); the record's groups stay."""
    record = _stored(section)
    record.update(_stamp(command), tables=tables)
    _save(record)


def _stamp(command: str) -> dict:
    return {
        "measured": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"),
        "machine": machine(),
        "revision": git_revision(),
        "command": command,
    }


def _stored(section: str) -> dict:
    target = path(section)
    return read(target) if target.exists() else {"format": FORMAT, "section": section, "groups": []}


def _save(record: dict) -> None:
    FOLDER.mkdir(exist_ok=True)
    write_text(path(record["section"]), json.dumps(record, indent=1) + "\n")


def _key(group: dict) -> tuple:
    return group["experiment"], tuple(group["overrides"])


def read(section_path: Path) -> dict:
    """One record, checked: a file that is not a record of this format raises ValueError."""
    try:
        record = json.loads(section_path.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"{section_path}: not JSON ({err})") from None
    missing = {"format", "section", "measured", "machine", "command", "groups"} - set(record)
    if missing:
        raise ValueError(
            f"{section_path}: not a benchmark record (no {', '.join(sorted(missing))})"
        )
    if record["format"] != FORMAT:
        raise ValueError(f"{section_path}: record format {record['format']}; allowed: {FORMAT}")
    for group in record["groups"]:
        missing = {"experiment", "overrides", "goal", "runs", "measured", "machine"} - set(group)
        if missing:
            raise ValueError(
                f"{section_path}: a group without {', '.join(sorted(missing))}"
                f" ({group.get('experiment', '?')})"
            )
    return record


def read_all(folder: Path | None = None) -> list[dict]:
    return [read(p) for p in sorted((folder or FOLDER).glob("*.json"))]


# ---- goals ----------------------------------------------------------------------------------


def target(run: dict, goal: dict) -> float | None:
    """The test mean return the goal asks of this run (walker: a fraction of policy
    iteration's on the same episodes), or None when it asks for none."""
    if "fraction" in goal:
        return goal["fraction"] * run["reference/policy_iteration_return"]
    return goal.get("return")


def meets(run: dict, goal: dict) -> bool:
    """Whether the run's delivered policy meets the goal on its test episodes."""
    if "bench/meets" in run:
        return bool(run["bench/meets"])
    wanted = target(run, goal)
    if wanted is not None and run["eval/mean_return"] < wanted:
        return False
    if "success" in goal and run.get("eval/success_rate", 0.0) < goal["success"]:
        return False
    return not goal.get("solved") or "solved/episodes" in run or "goal/frames" in run


def describe(goal: dict) -> str:
    """The goal in words, e.g. ">= 97% landed, mean >= 250, median <= 4 min"."""
    if "text" in goal:
        parts = [goal["text"]]
    else:
        parts = []
        if "success" in goal:
            parts.append(f">= {goal['success']:.0%} landed")
        if "fraction" in goal:
            parts.append(f"mean >= {goal['fraction']:.0%} of policy iteration's")
        elif "return" in goal:
            parts.append(f"mean >= {goal['return']:g}")
        if goal.get("solved"):
            parts.append("training criterion met")
    if "minutes" in goal:
        parts.append(f"median <= {goal['minutes']:g} min")
    return ", ".join(parts)


def wall_seconds(run: dict) -> float | None:
    for key in ("bench/wall_s", "run_s", "time/total_s"):
        if key in run:
            return float(run[key])
    return None
