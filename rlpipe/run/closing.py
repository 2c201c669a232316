"""The lines `rlpipe train` ends with: what was trained, the final evaluation with its intervals,
the goal, the wall clock, the run folder, and the commands a person runs next."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path
from typing import Any


def command(name: str = "rlpipe") -> str:
    """A console script of this environment as a person in this shell runs it: the bare name
    where it is on PATH, else its path (``.venv/bin/rlpipe`` from the repository)."""
    script = Path(sys.executable).with_name(name)
    found = shutil.which(name)
    if not script.exists() or (found and Path(found).resolve() == script.resolve()):
        return name
    try:
        return str(script.absolute().relative_to(Path.cwd()))
    except ValueError:
        return str(script)


def closing_lines(composed, summary: dict[str, Any], run_dir: str) -> list[str]:
    cfg = composed.cfg
    env = cfg.env.name + (f"/{cfg.env.task}" if hasattr(cfg.env, "task") else "")
    env = f"{env} ({cfg.env.id})" if hasattr(cfg.env, "id") else env
    lines = [
        f"rlpipe: trained {composed.experiment} ({cfg.algo.name} on {env}), seed {cfg.seed}: "
        + ", ".join(_counts(summary))
        + f" in {_duration(summary.get('time/total_s', 0.0))}"
    ]
    rlpipe = command()
    if "run/interrupted_by" in summary:
        lines.append(f"  interrupted by {summary['run/interrupted_by']}: resume with "
                     f"{rlpipe} train resume={run_dir}")  # fmt: skip
    if "eval/mean_return" in summary:
        delivered = ""
        if "delivered/kind" in summary:
            frames = int(summary["delivered/frames"])
            delivered = f" of the delivered policy ({summary['delivered/kind']} checkpoint, "
            delivered += f"{frames:,} frames)"
        lines.append(f"  final evaluation on test episodes{delivered}: " + _evaluation(summary))
    goal = _goal(cfg, summary)
    if goal:
        lines.append("  goal: " + goal)
    if summary.get("video/skipped"):
        lines.append(f"  videos skipped: {summary['video/skipped']}")
    lines.append(f"  run folder: {run_dir}")
    nxt = [f"{rlpipe} report {run_dir}", f"{rlpipe} eval {run_dir}"]
    if cfg.logger.wandb.mode == "offline":
        nxt.append(f"{command('wandb')} sync {run_dir}/wandb/offline-run-*")
    lines.append("  next: " + "   ".join(nxt))
    return lines


def _counts(summary: dict[str, Any]) -> list[str]:
    names = (("train/frames", "frames"), ("train/updates", "updates"))
    names += (("train/episodes", "training episodes"), ("train/iterations", "sweeps"))
    return [f"{int(summary[key]):,} {label}" for key, label in names if summary.get(key)]


def _evaluation(s: dict[str, Any]) -> str:
    text = f"{int(s.get('eval/episodes', 0))} episodes, mean return {s['eval/mean_return']:.1f}"
    if "eval/mean_return_low" in s:
        text += f" [{s['eval/mean_return_low']:.1f}, {s['eval/mean_return_high']:.1f}]"
    if "eval/success_rate" in s:
        text += f", success {s['eval/success_rate']:.1%}"
        if "eval/success_rate_low" in s:
            text += f" [{s['eval/success_rate_low']:.1%}, {s['eval/success_rate_high']:.1%}]"
    return text + " (95% intervals)" if "eval/mean_return_low" in s else text


def _goal(cfg, s: dict[str, Any]) -> str | None:
    ev = cfg.eval
    wanted = []
    reference = s.get("reference/policy_iteration_return")
    if ev.goal_fraction is not None and reference is not None:
        wanted.append(f"mean return >= {ev.goal_fraction:.0%} of policy iteration's {reference:g}")
    elif ev.goal_return is not None:
        wanted.append(f"mean return >= {ev.goal_return:g}")
    if ev.goal_success_rate is not None:
        wanted.append(f"success >= {ev.goal_success_rate:.0%}")
    if not wanted:
        return None
    what = " and ".join(wanted)
    if "goal/frames" in s:
        tries = int(s.get("goal/confirmations", 1))
        held_out = int(s.get("goal/confirm_episodes", 0))
        return (
            f"{what}: confirmed at {int(s['goal/frames']):,} frames on {held_out} held-out "
            f"episodes ({tries} confirmation{'s' if tries > 1 else ''} tried)"
        )
    crossing = s.get("first_crossing/frames")
    if crossing is not None:
        by = "the last 100 training episodes" if ev.goal_on == "train_last_100" else "a validation"
        return f"{what}: not confirmed (first met by {by} at {int(crossing):,} frames)"
    return f"{what}: not met"


def _duration(seconds: float) -> str:
    minutes, rest = divmod(float(seconds), 60.0)
    return f"{int(minutes)} min {rest:.0f} s" if minutes else f"{rest:.1f} s"
