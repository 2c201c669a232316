"""Every random stream of a run derives from ``numpy.random.SeedSequence`` of (run seed, purpose,
index): runs of different seeds share no stream, and the same seed gives the same run.

    stream(seed, "train", k)        the training worlds of collection worker k (k = 0 in process)
    stream(seed, "train", k, r)     worker k after the run's r-th resume (workers in other
                                    processes cannot hand their generators back)
    stream(seed, "validation")      the periodic evaluations that stop and select: the same
                                    episodes at every evaluation, so that checkpoints compare
                                    on equal terms
    stream(seed, "confirm", c)      the c-th confirmation of a goal: fresh held-out episodes each
    stream(seed, "test")            the test episodes: the final evaluation of the delivered
                                    policy and `rlpipe eval`; used for no decision
    stream(seed, "explore")         a tabular learner's own exploration generator
    stream(seed, "model", 0 | 1)    the walkers (0) and the random actions (1) of the rollouts
                                    the walker's 16-state model is estimated from
    stream(seed, "python" | "numpy" | "torch")   the global generators

A batched world spawns one stream per member from the one it is given (rlpipe.envs.seeding),
so member ``i`` of the training worlds draws from (seed, "train", k, i).
"""

from __future__ import annotations

import random

import numpy as np
import torch

PURPOSES = {
    "train": 0,
    "validation": 1,
    "confirm": 2,
    "test": 3,
    "python": 4,
    "numpy": 5,
    "torch": 6,
    "explore": 7,
    "model": 8,
}


def stream(seed: int, purpose: str, *index: int) -> np.random.SeedSequence:
    """The SeedSequence of ``purpose`` (and ``index``) in the run seeded ``seed``."""
    if purpose not in PURPOSES:
        raise ValueError(f"purpose={purpose!r}; allowed: one of {', '.join(PURPOSES)}")
    return np.random.SeedSequence(int(seed), spawn_key=(PURPOSES[purpose], *map(int, index)))


def integer(sequence: np.random.SeedSequence, bits: int = 63) -> int:
    """An integer seed of ``bits`` bits drawn from ``sequence`` (for APIs that take ints)."""
    words = sequence.generate_state(2, np.uint32)
    return (int(words[0]) | int(words[1]) << 32) & ((1 << bits) - 1)


def seed_everything(seed: int) -> None:
    """Seed Python's, NumPy's and torch's global generators from their streams of ``seed``."""
    random.seed(integer(stream(seed, "python")))
    np.random.seed(integer(stream(seed, "numpy"), bits=32))  # noqa: NPY002 - libraries use it
    torch.manual_seed(integer(stream(seed, "torch")))
