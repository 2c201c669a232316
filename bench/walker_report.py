"""The walker_learning section of bench/results.md from its runs (bench/walker_learning.py):
the runs, the interquartile means across seeds, and the two goals, met or not, with figures."""

from __future__ import annotations

import os
import statistics

from bench.common import describe_overrides, markdown_table

PI = "walker_mujoco_policy_iteration"
REINFORCE = "walker_mujoco_reinforce"
PPO = "walker_mujoco_ppo"
CONTINUOUS = "walker_mujoco_ppo_continuous"
LECTURE = "lecture gait"
GOAL_FRACTION = 0.95


def _interval(s: dict, key: str, digits: int) -> str:
    return f"{s[key]:.{digits}f} [{s[key + '_low']:.{digits}f}, {s[key + '_high']:.{digits}f}]"


def _iqm(values: list[float], digits: int) -> tuple[float, str]:
    from rlpipe.analysis.seeds import iqm_interval

    point, low, high = iqm_interval(values)
    return point, f"{point:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def _gait(name: str, s: dict) -> str:
    if name == PI:
        return " ".join(map(str, s["gait/model"])) + (" (the lecture's)" if s["gait/same_cycle"]
                                                     else "")  # fmt: skip
    return ""


def _run_rows(runs: dict[str, list[dict]]) -> list[list]:
    rows = []
    for name, results in runs.items():
        for s in results:
            goal = s.get("goal/frames")
            rows.append(
                [
                    name,
                    s["seed"],
                    f"{int(s['train/frames']):,}",
                    "-" if goal is None and name != REINFORCE else _frames(goal),
                    _interval(s, "eval/mean_return", 1),
                    _interval(s, "walk/mean_speed", 3),
                    f"{s['walk/fall_rate']:.0%}",
                    _gait(name, s),
                    f"{s['run_s']:.0f}",
                    s["load"],
                ]
            )
            if name == PI:
                rows.append(
                    [
                        f"{LECTURE} (same episodes)",
                        s["seed"],
                        "-",
                        "-",
                        _interval(s, "lecture/mean_return", 1),
                        _interval(s, "lecture_walk/mean_speed", 3),
                        f"{s['lecture_walk/fall_rate']:.0%}",
                        " ".join(map(str, s["gait/lecture"])),
                        "-",
                        "-",
                    ]
                )
    return rows


def _frames(value) -> str:
    return "not reached" if value is None else f"{int(value):,}"


def _methods(runs: dict[str, list[dict]]) -> dict[str, tuple[list[float], list[float]]]:
    """Method -> (test returns per seed, speeds per seed), the lecture gait included."""
    out = {}
    for name, results in runs.items():
        out[name] = ([s["eval/mean_return"] for s in results],
                     [s["walk/mean_speed"] for s in results])  # fmt: skip
        if name == PI:
            out[LECTURE] = ([s["lecture/mean_return"] for s in results],
                            [s["lecture_walk/mean_speed"] for s in results])  # fmt: skip
    return out


def _goal_reinforce(runs: dict[str, list[dict]]) -> str:
    if PI not in runs or REINFORCE not in runs:
        return "- Goal 1 (REINFORCE >= 95% of policy iteration's return): not measured"
    pi = {s["seed"]: s["eval/mean_return"] for s in runs[PI]}
    pairs = [(s["seed"], s["eval/mean_return"], pi[s["seed"]]) for s in runs[REINFORCE]]
    ratios = [f"{seed}: {ours / theirs:.1%}" for seed, ours, theirs in pairs]
    met_seeds = sum(ours >= GOAL_FRACTION * theirs for _, ours, theirs in pairs)
    iqm_ours, text_ours = _iqm([p[1] for p in pairs], 1)
    iqm_pi, text_pi = _iqm([p[2] for p in pairs], 1)
    met = met_seeds == len(pairs)  # on every seed, as every rlpipe goal; the IQM beside it
    frames = [s.get("goal/frames") for s in runs[REINFORCE]]
    reached = sorted(f for f in frames if f is not None)
    median = f", median {statistics.median(reached):,.0f} frames" if reached else ""
    return (
        f"- Goal 1, REINFORCE >= {GOAL_FRACTION:.0%} of the learned-model policy iteration's "
        f"return (same test episodes) on every seed: **{'met' if met else 'NOT met'}**, "
        f"{met_seeds} of {len(pairs)} seeds at >= {GOAL_FRACTION:.0%} (per seed, "
        f"{', '.join(ratios)}); IQM {text_ours} against {text_pi}: {iqm_ours / iqm_pi:.1%}. "
        f"REINFORCE's own goal "
        f"(95% of policy iteration on its validation episodes, confirmed on 100 held-out ones) "
        f"was confirmed on {len(reached)} of {len(frames)} seeds{median}."
    )


def _goal_speed(methods: dict[str, tuple[list[float], list[float]]]) -> str:
    if CONTINUOUS not in methods:
        return "- Goal 2 (continuous PPO faster than the best discrete gait): not measured"
    discrete = {name: _iqm(speeds, 3) for name, (_, speeds) in methods.items()
                if name != CONTINUOUS}  # fmt: skip
    if not discrete:
        return "- Goal 2: no discrete method measured"
    best = max(discrete, key=lambda name: discrete[name][0])
    ours, text = _iqm(methods[CONTINUOUS][1], 3)
    margin = ours / discrete[best][0]
    slowest = min(methods[CONTINUOUS][1])
    fastest = max(v for name, (_, speeds) in methods.items() if name != CONTINUOUS for v in speeds)
    met = slowest > fastest  # every seed's walk faster than every discrete gait's on any seed
    return (
        f"- Goal 2, continuous PPO walks faster than the best discrete gait, on every seed: "
        f"**{'met' if met else 'NOT met'}**. IQM speed {text} m/s against {best}'s "
        f"{discrete[best][1]} m/s ({margin:.2f}x); its slowest seed {slowest:.3f} m/s against "
        f"the fastest discrete run's {fastest:.3f} m/s."
    )


def report(runs: dict[str, list[dict]], extra: dict[str, list[str]], wall_s: float) -> str:
    """The section's markdown."""
    methods = _methods(runs)
    summary_rows = []
    for name, (returns, speeds) in methods.items():
        summary_rows.append([name, len(returns), _iqm(returns, 1)[1], _iqm(speeds, 3)[1]])
    budgets = describe_overrides(extra)
    lines = [
        f"Runs: {budgets}. Whole benchmark {wall_s / 60:.1f} min of wall clock on "
        f"{os.cpu_count()} cores shared with other work (the 1-minute load average before / "
        "after each run is in the table). Every figure: the delivered policy on its run's 100 "
        "test episodes (the same 100 for every method of a seed), 95% bootstrap intervals; "
        "speed = the torso's forward distance over the episode's duration.",
        "",
        _goal_reinforce(runs),
        _goal_speed(methods),
        "",
        "Across seeds (interquartile mean, stratified bootstrap 95% interval):",
        "",
        markdown_table(["method", "seeds", "test return", "speed (m/s)"], summary_rows),
        "",
        markdown_table(
            [
                "run",
                "seed",
                "frames",
                "goal frames",
                "test return",
                "speed (m/s)",
                "falls",
                "gait",
                "run s",
                "load",
            ],
            _run_rows(runs),
        ),  # fmt: skip
    ]
    return "\n".join(lines)
