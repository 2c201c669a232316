"""Seeds of batched worlds: every member of a batch draws from its own, independent stream.

A batch seeded ``seed`` (an int, a ``numpy.random.SeedSequence`` or None) gives member ``i`` the
stream ``SeedSequence(seed.entropy, spawn_key=seed.spawn_key + (i,))``: numpy's own spawning,
so the members' streams are independent of each other, and batches seeded differently share no
stream. (Seeding member ``i`` with ``seed + i``, as rlpipe once did, made the batches of seeds 0
and 1 share all their members but one.) ``seed`` may also be a list of one ``SeedSequence`` per
member, used as given; so member ``i`` of a batch seeded ``s`` replays exactly as the one member
of a batch seeded ``[member_seeds(s, n)[i]]``.

Callers that need several independent batches (training, validation and test worlds of one
run) seed each with its own ``SeedSequence`` (rlpipe derives them from the run's seed, a purpose
and an index); the worlds here know nothing of that.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

Seed = int | np.random.SeedSequence | Sequence[np.random.SeedSequence] | None
"""What a batched world takes as its seed (see the module's docstring)."""


def as_seed_sequence(seed: int | np.random.SeedSequence | None) -> np.random.SeedSequence:
    """``seed`` as a SeedSequence (None: fresh entropy from the operating system)."""
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
        raise ValueError(
            f"seed={seed!r} is not allowed: expected an int >= 0, a numpy SeedSequence, a list of "
            "SeedSequences (one per world) or None"
        )
    if seed is not None and seed < 0:
        raise ValueError(f"seed={seed!r} is not allowed: expected an int >= 0")
    return np.random.SeedSequence(None if seed is None else int(seed))


def member_seeds(seed: Seed, n: int) -> list[np.random.SeedSequence]:
    """The SeedSequence of each of the ``n`` members of a batch seeded ``seed``."""
    if isinstance(seed, (list, tuple)):
        if len(seed) != n or not all(isinstance(s, np.random.SeedSequence) for s in seed):
            raise ValueError(
                f"seed is a list of {len(seed)} items: expected {n} numpy SeedSequences, one "
                "per world"
            )
        return list(seed)
    root = as_seed_sequence(seed)
    return [np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, i)) for i in range(n)]


def member_generators(seed: Seed, n: int) -> list[np.random.Generator]:
    """One ``numpy.random.Generator`` per member of a batch seeded ``seed``."""
    return [np.random.default_rng(s) for s in member_seeds(seed, n)]


def int_seeds(seed: Seed, n: int) -> list[int]:
    """An integer seed per member (128 bits of its SeedSequence), for worlds that take only an
    int, such as Gymnasium's ``reset(seed=...)``."""
    out = []
    for s in member_seeds(seed, n):
        words = s.generate_state(4, np.uint32)
        out.append(sum(int(w) << (32 * k) for k, w in enumerate(words)))
    return out


def generator_states(generators: Sequence[np.random.Generator]) -> list[dict[str, Any]]:
    """The states of ``generators`` (plain dicts: a checkpoint can hold them)."""
    return [g.bit_generator.state for g in generators]


def set_generator_states(
    generators: Sequence[np.random.Generator], states: Sequence[dict[str, Any]]
) -> None:
    """Put ``generators`` back into ``states`` (one per generator, as generator_states gave)."""
    if len(states) != len(generators):
        raise ValueError(
            f"{len(states)} generator states for {len(generators)} worlds: expected one per world"
        )
    for generator, state in zip(generators, states):
        generator.bit_generator.state = state
