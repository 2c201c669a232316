"""Sum and min segment trees in NumPy, with the interface of TorchRL's C++ ones.

Why: TorchRL 0.15.0's compiled extension (``torchrl._torchrl``) does not load against the torch
2.13.0 this project pins ("undefined symbol: torch::autograd::_wrap_outputs..."), and its
``PrioritizedSampler`` needs ``SumSegmentTreeFp32`` / ``MinSegmentTreeFp32`` from it. These
trees take their place, so TorchRL's ``PrioritizedSampler`` (alpha, beta, eps, max priority,
importance weights) and ``TensorDictPrioritizedReplayBuffer`` run unchanged on top of them.

Layout: a complete binary tree over ``capacity`` leaves (the smallest power of two above
``size``); node 1 is the root, node i has children 2i and 2i + 1, leaf j is node capacity + j.
Updates and queries are vectorized over the batch of indices, one NumPy call per tree level.
"""

from __future__ import annotations

import numpy as np
import torch
from torchrl.data.replay_buffers.samplers import PrioritizedSampler
from torchrl.data.replay_buffers.samplers import prioritized as _torchrl_prioritized

TORCHRL_TREES = _torchrl_prioritized.SumSegmentTreeFp32 is not None
"""Whether TorchRL's own C++ trees loaded (then TensorDictPrioritizedReplayBuffer is used)."""


class SegmentTree:
    """A segment tree reducing leaves with ``op`` (``np.add`` or ``np.minimum``)."""

    def __init__(self, size: int, op, identity: float, dtype=np.float32):
        self.size = int(size)
        self.capacity = 1
        while self.capacity <= self.size:
            self.capacity <<= 1
        self.op, self.identity = op, identity
        self.values = np.full(2 * self.capacity, identity, dtype=dtype)

    def __len__(self) -> int:
        return self.size

    def __getitem__(self, index):
        leaves = self.values[_as_index(index) | self.capacity]
        return torch.from_numpy(leaves) if isinstance(index, torch.Tensor) else leaves

    def __setitem__(self, index, value) -> None:
        nodes = _as_index(index).reshape(-1) | self.capacity
        value = value.detach().cpu().numpy() if isinstance(value, torch.Tensor) else value
        self.values[nodes] = np.asarray(value, dtype=self.values.dtype).reshape(-1)
        nodes = np.unique(nodes >> 1)
        while nodes.size and nodes[0] >= 1:
            self.values[nodes] = self.op(self.values[2 * nodes], self.values[2 * nodes + 1])
            if nodes[0] == 1:
                break
            nodes = np.unique(nodes >> 1)

    def query(self, left: int, right: int) -> float:
        """The reduction of leaves [left, right)."""
        if left <= 0 and right >= self.size:
            return self.values[1].item()
        result = self.identity
        left, right = int(left) | self.capacity, int(right) | self.capacity
        while left < right:
            if left & 1:
                result = self.op(result, self.values[left])
                left += 1
            if right & 1:
                right -= 1
                result = self.op(result, self.values[right])
            left >>= 1
            right >>= 1
        return float(result)


class SumSegmentTree(SegmentTree):
    def __init__(self, size: int, dtype=np.float32):
        super().__init__(size, np.add, 0.0, dtype)

    def scan_lower_bound(self, value):
        """For each value, the first leaf whose prefix sum is >= value (``size`` if none)."""
        as_tensor = isinstance(value, torch.Tensor)
        rest = (value.cpu().numpy() if as_tensor else np.asarray(value)).astype(np.float64)
        node = np.ones(rest.shape, dtype=np.int64)
        while node.size and node[0] < self.capacity:  # every node sits on the same level
            node <<= 1
            left = self.values[node]
            right = rest > left
            rest = np.where(right, rest - left, rest)
            node |= right
        index = node ^ self.capacity
        index[np.asarray(value if not as_tensor else value.cpu().numpy()) > self.values[1]] = (
            self.size
        )
        return torch.from_numpy(index) if as_tensor else index


class MinSegmentTree(SegmentTree):
    def __init__(self, size: int, dtype=np.float32):
        super().__init__(size, np.minimum, np.finfo(dtype).max, dtype)


class NumpyPrioritizedSampler(PrioritizedSampler):
    """TorchRL's PrioritizedSampler on the NumPy trees above (CPU only)."""

    def _init(self) -> None:
        dtype = np.float64 if self.dtype in (torch.double, torch.float64) else np.float32
        self._sum_tree = SumSegmentTree(self._max_capacity, dtype)
        self._min_tree = MinSegmentTree(self._max_capacity, dtype)
        self._max_priority = None


def _as_index(index) -> np.ndarray:
    if isinstance(index, torch.Tensor):
        return index.detach().cpu().numpy().astype(np.int64)
    return np.asarray(index, dtype=np.int64)
