"""Replay: uniform or prioritized buffers of the most recent transitions (TorchRL's
``TensorDictReplayBuffer`` / ``TensorDictPrioritizedReplayBuffer``, on the NumPy segment trees of
segment_tree.py where TorchRL's C++ ones do not load), and n-step returns."""

from __future__ import annotations

import torch
from torch import nn
from torchrl.data import (
    LazyTensorStorage,
    TensorDictPrioritizedReplayBuffer,
    TensorDictReplayBuffer,
)
from torchrl.data.postprocs import MultiStep

from . import segment_tree


def replay_buffer(
    algo, total_frames: int, prefetch: int = 0, device: torch.device | str = "cpu"
) -> TensorDictReplayBuffer:
    """Uniform or prioritized replay of the most recent ``buffer_size`` transitions, stored on
    ``device``; ``prefetch``: mini-batches TorchRL samples ahead in a thread (0: none)."""
    storage = LazyTensorStorage(max_size=algo.buffer_size, device=device)
    kwargs = {"storage": storage, "batch_size": algo.batch_size}
    if prefetch:
        kwargs["prefetch"] = prefetch
    if algo.prioritized:
        if segment_tree.TORCHRL_TREES:
            return TensorDictPrioritizedReplayBuffer(
                alpha=algo.alpha, beta=algo.beta_start, priority_key="td_error", **kwargs
            )
        sampler = segment_tree.NumpyPrioritizedSampler(
            max_capacity=algo.buffer_size, alpha=algo.alpha, beta=algo.beta_start
        )
        return TensorDictReplayBuffer(sampler=sampler, priority_key="td_error", **kwargs)
    return TensorDictReplayBuffer(**kwargs)


class NStepReturns(nn.Module):
    """n-step returns of a collected batch: TorchRL's ``MultiStep`` postproc, plus the done
    flags of each window's last step.

    ``MultiStep`` sums the discounted rewards and moves ``("next", "observation")`` n steps on,
    but leaves ``("next", "terminated")`` at step t's own value, so a window that runs into a
    terminal state would bootstrap from the value of the terminal observation
    (tests/test_dqn.py shows it). Windows are cut at episode ends and at the batch's end
    (``steps_to_next_obs`` then is < n and the value estimator discounts by gamma^steps).
    """

    def __init__(self, gamma: float, n_steps: int):
        super().__init__()
        self.multi_step = MultiStep(gamma=gamma, n_steps=n_steps)

    def forward(self, batch):
        out = self.multi_step(batch)
        steps = out["steps_to_next_obs"].reshape(batch.shape)
        time = batch.ndim - 1
        shape = [1] * time + [batch.shape[-1]]
        last = torch.arange(batch.shape[-1]).reshape(shape) + steps - 1
        for key in ("done", "terminated", "truncated"):
            flag = batch["next", key]
            index = last.reshape(*last.shape, *([1] * (flag.ndim - batch.ndim)))
            out["next", key] = flag.gather(time, index.expand_as(flag))
        return out


TRANSITION_KEYS = (
    "observation",
    "action",
    ("next", "observation"),
    ("next", "reward"),
    ("next", "done"),
    ("next", "terminated"),
    ("next", "truncated"),
)
"""What DQNLoss reads of a transition (and, for n-step windows, "steps_to_next_obs", "gamma",
"nonterminal"): the replay buffer keeps only these (the collector's batches carry twice as many
entries: Q-values, episode returns, success flags, ...), which makes sampling cheaper and a saved
buffer smaller."""
N_STEP_KEYS = ("steps_to_next_obs", "gamma", "nonterminal")


def transitions(batch):
    """A collected batch, flat, with the entries the loss reads (TRANSITION_KEYS)."""
    present = batch.keys(True)
    keys = [*TRANSITION_KEYS, *(k for k in N_STEP_KEYS if k in present)]
    return batch.select(*keys).reshape(-1)


def update_priorities(replay_buffer: TensorDictReplayBuffer, sample) -> None:
    """Set the sampled transitions' priorities to |TD error| (Schaul et al. 2016; the sampler
    adds its eps and raises the sum to alpha). TorchRL's DQNLoss writes the *squared* error into
    ``td_error``, which as it is would make the priority |delta|^(2 alpha)."""
    sample.set("td_error", sample.get("td_error").sqrt())
    replay_buffer.update_tensordict_priority(sample)
