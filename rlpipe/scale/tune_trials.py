"""The trials of `rlpipe tune`: one Optuna trial is one normal rlpipe run, and a worker is a loop
of trials against the study's storage (the same loop in this process, in a worker process or
in a Ray task).

A trial asks TPE for its parameters (``study.ask``), composes them as overrides onto the search's
fixed overrides, and trains with the ``train`` function the command line hands in. After each
validation the run's validation hook (rlpipe.run.session.observing_validations) reports the best
validation score so far to the trial, and the pruner may end the run there; the trial's value
is its best validation score (``objective``). Test episodes decide nothing.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import optuna
from optuna.trial import TrialState

from rlpipe.config import Composed, Param, RlpipeError, compose_run, override_value
from rlpipe.run.session import EXIT_CODES, observing_validations

RETURN_SCALE = 1000.0
"""Returns of this size move the tie-break of a success-rate objective by about half its span."""
CUT_OFF = "cut_off"
"""The study's user attribute listing the trials a kill or a signal cut off (run again)."""
DONE = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)


def objective(score: tuple[float, ...] | list[float], episodes: int) -> float:
    """One number that orders validation scores as Protocol.score does: the mean return; or,
    where the goal has a success rate, the rate plus a tie-break by the mean return worth less
    than one validation episode (1 / (episodes + 1) at most), so that a higher rate always
    wins and equal rates are ordered by their mean returns."""
    if len(score) == 1:
        return float(score[0])
    rate, mean = score
    return float(rate) + 0.5 * (1.0 + math.tanh(mean / RETURN_SCALE)) / (episodes + 1)


def distributions(space: list[Param]) -> dict[str, optuna.distributions.BaseDistribution]:
    """The space as Optuna distributions (list choices as their override text)."""
    out: dict[str, optuna.distributions.BaseDistribution] = {}
    for p in space:
        if p.kind == "categorical":
            choices = [override_value(c) if isinstance(c, tuple) else c for c in p.choices]
            out[p.key] = optuna.distributions.CategoricalDistribution(choices)
        elif p.kind == "int":
            out[p.key] = optuna.distributions.IntDistribution(
                p.low, p.high, log=p.log, step=p.step or 1
            )
        else:
            out[p.key] = optuna.distributions.FloatDistribution(
                p.low, p.high, log=p.log, step=p.step
            )
    return out


def param_overrides(params: dict[str, Any]) -> list[str]:
    """A trial's parameters as Hydra overrides."""
    return [f"{key}={override_value(value)}" for key, value in params.items()]


@dataclass
class Reporter:
    """The validation hook of one trial: reports the best score so far at each validation's
    frame count and asks the pruner whether to stop."""

    trial: optuna.Trial
    episodes: int
    best: tuple[float, ...] | None = None
    best_frames: int | None = None
    pruned_at: int | None = None
    curve: list[tuple[int, float]] = field(default_factory=list)

    def __call__(self, frames: int, best: tuple[float, ...]) -> str | None:
        if best != self.best:
            self.best, self.best_frames = tuple(best), frames
        value = objective(best, self.episodes)
        self.curve.append((frames, value))
        self.trial.report(value, step=frames)
        if self.trial.should_prune():
            self.pruned_at = frames
            return "pruned"
        return None


def cut_off(study: optuna.Study) -> set[int]:
    return set(study.user_attrs.get(CUT_OFF, []))


def counted(study: optuna.Study) -> tuple[int, int]:
    """(trials finished, trials running): the cut-off ones do not count (they run again)."""
    skipped = cut_off(study)
    trials = study.get_trials(deepcopy=False)
    finished = sum(t.state in DONE and t.number not in skipped for t in trials)
    return finished, sum(t.state == TrialState.RUNNING for t in trials)


def rerun_cut_off(study: optuna.Study, trial_number: int, params: dict[str, Any]) -> None:
    """Mark a trial as cut off (failed, not counted) and queue its parameters again."""
    study.set_user_attr(CUT_OFF, sorted(cut_off(study) | {trial_number}))
    study.enqueue_trial(params, user_attrs={"rerun_of": trial_number})


@dataclass
class Search:
    """What every worker of one search needs (tune.json, read)."""

    root: str
    experiment: str
    fixed: list[str]
    """The overrides every trial shares (experiment and seed included)."""
    space: list[Param]
    trials: int
    group: str
    episodes: int
    """Validation episodes of a trial (the objective's tie-break)."""


def run_trial(
    study: optuna.Study, search: Search, train: Callable[[Composed], int]
) -> tuple[int, str]:
    """Ask for one trial, train it, tell its result; (the run's exit code, a line about it)."""
    trial = study.ask(distributions(search.space))
    code, line = _train_trial(study, trial, search, train)
    return code, f"trial {trial.number}: {line}"


def _train_trial(
    study: optuna.Study, trial: optuna.Trial, search: Search, train: Callable[[Composed], int]
) -> tuple[int, str]:
    run_dir = os.path.join(search.root, "trials", str(trial.number))
    trial.set_user_attr("run_dir", run_dir)
    overrides = [
        *search.fixed,
        *param_overrides(trial.params),
        f"run_dir={run_dir}",
        f"logger.wandb.group={search.group}",
    ]
    reporter = Reporter(trial, search.episodes)
    try:
        composed = compose_run(overrides)
        with observing_validations(reporter):
            code = train(composed)
    except RlpipeError as err:  # a sampled combination the config refuses, a NaN, ...
        trial.set_user_attr("error", str(err))
        study.tell(trial, state=TrialState.FAIL)
        return getattr(err, "exit_code", 2), f"failed: {err}"
    except KeyboardInterrupt:  # a second Ctrl-C: cut off, to be run again on resume
        study.tell(trial, state=TrialState.FAIL)
        rerun_cut_off(study, trial.number, trial.params)
        raise
    except BaseException:
        study.tell(trial, state=TrialState.FAIL)
        raise
    if reporter.best is not None:
        trial.set_user_attr("score", list(reporter.best))
        trial.set_user_attr("best_frames", reporter.best_frames)
    if code in EXIT_CODES.values():  # interrupted: cut off, to be run again on resume
        study.tell(trial, state=TrialState.FAIL)
        rerun_cut_off(study, trial.number, trial.params)
        return code, f"interrupted (exit {code}); it runs again on resume"
    if reporter.pruned_at is not None:
        trial.set_user_attr("pruned_at", reporter.pruned_at)
        study.tell(trial, state=TrialState.PRUNED)
        return code, f"pruned at {reporter.pruned_at} frames ({reporter.curve[-1][1]:.4g})"
    if code != 0 or reporter.best is None:
        why = f"exit {code}" if code else "no validation"
        trial.set_user_attr("error", why)
        study.tell(trial, state=TrialState.FAIL)
        return code, f"failed ({why})"
    value = objective(reporter.best, search.episodes)
    study.tell(trial, value)
    return code, f"objective {value:.6g} (best validation at {reporter.best_frames} frames)"


def work(
    study: optuna.Study,
    search: Search,
    train: Callable[[Composed], int],
    after: Callable[[], None] | None = None,
    parent_alive: Callable[[], bool] | None = None,
) -> int:
    """Run trials until ``search.trials`` are finished or in flight; ``after`` runs after each
    trial (the workers rewrite best.yaml there). A worker process passes ``parent_alive``
    (whether the `rlpipe tune` that started it still runs) and stops before its next trial once
    that one is gone. Returns 130/143 if a trial was interrupted, else 0."""
    while True:
        finished, running = counted(study)
        gone = parent_alive is not None and not parent_alive()
        if finished + running >= search.trials or gone:
            return 0
        code, line = run_trial(study, search, train)
        finished, _ = counted(study)
        print(f"[tune {finished}/{search.trials}] {line}", flush=True)
        if after is not None:
            after()
        if code in EXIT_CODES.values():
            return code
