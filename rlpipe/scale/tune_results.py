"""What a search leaves besides its trials' run folders: ``trials.csv`` (one row per trial) and
``best.yaml`` (the best completed trial as a preset `rlpipe train preset=FILE` takes), both
rewritten atomically after every trial, and the lines `rlpipe tune` ends with."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import optuna
import yaml
from optuna.trial import FrozenTrial, TrialState

from rlpipe.run.fileio import write_text

from .tune_trials import cut_off, param_overrides

COLUMNS = ("number", "state", "objective", "mean_return", "success_rate", "best_frames")
COLUMNS_AFTER = ("pruned_at", "rerun_of", "error", "run_dir")


def best_trial(study: optuna.Study) -> FrozenTrial | None:
    """The completed trial of the highest objective (None before one completes)."""
    done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    return max(done, key=lambda t: (t.value, -t.number)) if done else None


def trial_rows(study: optuna.Study, space: list[str]) -> list[dict[str, Any]]:
    """One dict per trial: its state ("cut_off" for a trial a kill ended), objective, the
    validation figures behind it, its parameters and run folder."""
    skipped = cut_off(study)
    rows = []
    for t in study.get_trials(deepcopy=False):
        score = t.user_attrs.get("score") or []
        state = "cut_off" if t.number in skipped else t.state.name.lower()
        rows.append(
            {
                "number": t.number,
                "state": state,
                "objective": t.value if t.value is not None else "",
                "mean_return": score[-1] if score else "",
                "success_rate": score[0] if len(score) == 2 else "",
                "best_frames": t.user_attrs.get("best_frames", ""),
                **{key: t.params.get(key, "") for key in space},
                **{key: t.user_attrs.get(key, "") for key in COLUMNS_AFTER},
            }
        )
    return rows


def write_results(root: str | Path, study: optuna.Study, meta: dict) -> None:
    """Rewrite trials.csv and best.yaml from the study as it is now."""
    root = Path(root)
    space = list(meta["space"])
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=[*COLUMNS, *space, *COLUMNS_AFTER])
    writer.writeheader()
    writer.writerows(trial_rows(study, space))
    write_text(root / "trials.csv", buffer.getvalue())
    best = best_trial(study)
    if best is not None:
        write_text(root / "best.yaml", preset_text(root, best, meta))


def preset_text(root: Path, best: FrozenTrial, meta: dict) -> str:
    """best.yaml: the experiment, the trial's overrides (the search's fixed ones and its
    parameters), and ``about`` (what the search found; read by no run)."""
    score = best.user_attrs.get("score", [])
    preset = {
        "experiment": meta["experiment"],
        "overrides": [*meta["fixed"], *param_overrides(best.params)],
        "about": {
            "search": str(root),
            "trial": best.number,
            "objective": best.value,
            "validation_score": score,
            "best_frames": best.user_attrs.get("best_frames"),
            "run_dir": best.user_attrs.get("run_dir"),
            "params": dict(best.params),
        },
    }
    head = (
        f"# The best trial of `rlpipe tune` in {root} (trial {best.number}).\n"
        f"# Train it: rlpipe train preset={root / 'best.yaml'} [key=value ...]\n"
    )
    return head + yaml.safe_dump(preset, sort_keys=False)


def closing_lines(root: Path, study: optuna.Study, meta: dict) -> list[str]:
    """What a person reads at the end: trials by state, the best one, the next commands."""
    rows = trial_rows(study, list(meta["space"]))
    states: dict[str, int] = {}
    for row in rows:
        states[row["state"]] = states.get(row["state"], 0) + 1
    lines = [
        f"tune: {meta['experiment']}, {len(rows)} trials ("
        + ", ".join(f"{n} {s}" for s, n in sorted(states.items()))
        + f"), folder {root}"
    ]
    best = best_trial(study)
    if best is None:
        return [*lines, "no trial completed yet: no best.yaml"]
    params = " ".join(param_overrides(best.params))
    lines += [
        f"best: trial {best.number}, objective {best.value:.6g}: {params}",
        f"train it: rlpipe train preset={root / 'best.yaml'}",
        f"report:   rlpipe report {root}",
    ]
    return lines
