"""The gradient step every learning family shares (DQN, PQN, A2C/PPO, REINFORCE), and the
learning-rate schedule over a run's frames.

A family computes its loss terms; ``UpdateStep`` does the rest the same way for all of them:

    zero the gradients -> backward -> clip the gradient norm (foreach) -> the non-finite policy
    (algo.on_nonfinite: stop the run naming the metric, or skip the batch) -> optimizer step

and returns the metrics under the same names in every family: the terms it was given,
``loss/total`` where the total is a sum of several terms, ``train/grad_norm`` and
``train/skipped_batches``.
"""

from __future__ import annotations

import re
import warnings

import torch
from torch.optim.lr_scheduler import LambdaLR

from rlpipe.run.bookkeeping import first_nonfinite, refuse_nonfinite

ADVICE = "lower algo.lr, set algo.max_grad_norm, or algo.on_nonfinite=skip"


class UpdateStep:
    """One gradient step on a loss: ``step(total, terms)``; ``terms`` (metric name -> tensor)
    are the loss's parts to log, ``total`` what is minimised (a single term may be the total)."""

    def __init__(self, params, optim: torch.optim.Optimizer, algo):
        self.params = list(params)
        self.optim = optim
        self.max_grad_norm = algo.max_grad_norm or float("inf")
        self.skip_nonfinite = algo.on_nonfinite == "skip"

    def __call__(self, total: torch.Tensor, terms: dict[str, torch.Tensor]) -> dict:
        name = next(iter(terms)) if len(terms) == 1 else "loss/total"
        self.optim.zero_grad(set_to_none=True)
        total.backward()
        norm = torch.nn.utils.clip_grad_norm_(self.params, self.max_grad_norm, foreach=True)
        checked = {name: total, "train/grad_norm": norm}
        if not self.skip_nonfinite:  # one check on either path
            refuse_nonfinite(checked, ADVICE)
        elif first_nonfinite(checked) is not None:
            self.optim.zero_grad(set_to_none=True)
            return {"train/skipped_batches": torch.tensor(1.0)}
        self.optim.step()
        logged = {key: value.detach() for key, value in terms.items()}
        if name == "loss/total":
            logged[name] = total.detach()
        return {
            **logged,
            "train/grad_norm": norm.detach(),
            "train/skipped_batches": torch.tensor(0.0),
        }


def linear_lr(optim, lr: float, lr_end: float | None, cfg) -> LambdaLR:
    """The learning rate falling linearly from ``lr`` to ``lr_end`` over
    collector.total_frames, stepped after each batch's updates (the batch collected after ``b``
    batches trains at the rate of frame ``b * frames_per_batch``); ``lr_end`` None: constant."""
    end = lr if lr_end is None else lr_end
    per_batch = cfg.collector.frames_per_batch / cfg.collector.total_frames

    def factor(batches: int) -> float:
        return 1.0 + min(batches * per_batch, 1.0) * (end / lr - 1.0)

    return LambdaLR(optim, factor)


def step_schedule(schedule: LambdaLR) -> float:
    """The schedule's step after a batch (whether or not the batch trained: the schedule runs on
    frames, not on optimizer steps); returns the rate the next batch trains at."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", re.escape("Detected call of `lr_scheduler.step()`"))
        schedule.step()
    return schedule.get_last_lr()[0]
