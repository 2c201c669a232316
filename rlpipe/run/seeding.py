"""One function seeds everything a run draws from."""

from __future__ import annotations

import random

import numpy as np
import torch


def seed_everything(seed: int, *envs) -> None:
    """Seed Python, NumPy and torch, then every env given (TorchRL ``set_seed``)."""
    random.seed(seed)
    np.random.seed(seed % 2**32)  # noqa: NPY002 - libraries draw from the global one
    torch.manual_seed(seed)
    for env in envs:
        env.set_seed(seed)
