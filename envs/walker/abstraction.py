"""The lecture's abstraction of the walker: 16 states from the legs, and a FiniteMDP estimated
from rollouts of the physical walker.

Each leg is in one of the Cartoon Walker's four positions, 0 back-down, 1 back-up, 2 forward-up,
3 forward-down, and the walker in ``s = 4 * L + R`` (``envs/cartoon_walker.py``). Here a position
is a pair of servo targets: the lift ``LIFT_UP`` (up) or ``LIFT_DOWN`` (down, pressed onto the
lift's stop) and the hip ``+HIP_SWING`` (forward) or ``-HIP_SWING`` (back). Targets are carried
encoded in [-1, 1] (-1 down or back, +1 up or forward), the continuous action's units, so the
four positions are the corners and any continuous target has an index (thresholds at 0).
:func:`measured_states` reads the same index from the joints themselves.

:func:`estimate_finite_mdp` counts the transitions of that index (the one the env observes)
under random actions and turns them into a :class:`~rlpipe.envs.FiniteMDP` with a 17th,
terminal state for a fall (an episode of the physical walker ends there).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import cartoon_walker as cartoon
from ..finite import FiniteMDP
from .physics import LEFT_HIP, LEFT_LIFT, RIGHT_HIP, RIGHT_LIFT

NUM_STATES = 16
ACTION_NAMES = ("right up/down", "right back/fwd", "left up/down", "left back/fwd")
BAD_STATES = cartoon.BAD_STATES
"""Both legs up: the walker sinks onto its retracted legs and falls (tested)."""
#: Hip target of a leg forward (+) or back (-), rad; lift target of a leg up / down, m (down
#: lies below the lift's stop at 0, so the servo presses a standing leg onto the stop).
HIP_SWING = 0.25
LIFT_UP = 0.10
LIFT_DOWN = -0.06
#: Per position 0..3: is the leg up, is it forward.
POSITION_UP = np.array([False, True, True, False])
POSITION_FORWARD = np.array([False, False, True, True])
_POSITION_TARGETS = np.stack(
    [np.where(POSITION_UP, 1.0, -1.0), np.where(POSITION_FORWARD, 1.0, -1.0)], 1
)
#: Encoded targets (right lift, right hip, left lift, left hip) of each of the 16 states.
STATE_TARGETS = np.array(
    [np.concatenate([_POSITION_TARGETS[s % 4], _POSITION_TARGETS[s // 4]]) for s in range(16)]
)
FALLEN = NUM_STATES
"""The estimated model's terminal state: the walker fell (the episode ends)."""


def positions(up: np.ndarray, forward: np.ndarray) -> np.ndarray:
    """Leg positions 0..3 of boolean arrays ``up`` and ``forward``."""
    up, forward = np.asarray(up, dtype=bool), np.asarray(forward, dtype=bool)
    return 2 * forward + (up ^ forward)


def targets_of_states(states: np.ndarray) -> np.ndarray:
    """Encoded servo targets (N, 4) of 16-state indices (N,)."""
    return STATE_TARGETS[states]


def state_of_targets(encoded: np.ndarray) -> np.ndarray:
    """16-state index (N,) of encoded targets (N, 4): a lift above 0 is up, a hip above 0 is
    forward."""
    right = positions(encoded[:, 0] > 0.0, encoded[:, 1] > 0.0)
    left = positions(encoded[:, 2] > 0.0, encoded[:, 3] > 0.0)
    return 4 * left + right


def decode_targets(encoded: np.ndarray) -> np.ndarray:
    """Servo targets (N, 4) in metres and radians of encoded targets (N, 4) in [-1, 1]."""
    servo = np.empty_like(encoded, dtype=np.float64)
    lift = LIFT_DOWN + (encoded[:, 0::2] + 1.0) * (0.5 * (LIFT_UP - LIFT_DOWN))
    servo[:, 0::2] = lift
    servo[:, 1::2] = encoded[:, 1::2] * HIP_SWING
    return servo


def measured_states(qpos: np.ndarray) -> np.ndarray:
    """16-state index (N,) read from the joints (qpos (N, 9)): a leg lifted by more than half of
    ``LIFT_UP`` is up, a hip at a positive angle is forward."""
    right = positions(qpos[:, RIGHT_LIFT] > LIFT_UP / 2, qpos[:, RIGHT_HIP] > 0.0)
    left = positions(qpos[:, LEFT_LIFT] > LIFT_UP / 2, qpos[:, LEFT_HIP] > 0.0)
    return 4 * left + right


@dataclass
class TransitionCounts:
    """What :func:`count_transitions` saw: ``counts`` [17, 4, 17] of (s, a, s') (s' = FALLEN
    for a fall), ``reward_sum`` [17, 4] of the rewards, and ``agreement``: the fraction of
    steps whose legs ended where their targets are (:func:`measured_states`)."""

    counts: np.ndarray
    reward_sum: np.ndarray
    agreement: float


def count_transitions(env_or_batch: Any, steps: int, seed: int | None = 0) -> TransitionCounts:
    """Step every walker of ``env_or_batch`` (a discrete ``WalkerEnv`` or ``WalkerBatch``)
    ``steps`` times with uniformly random actions (from ``numpy.random.default_rng(seed)``; the
    walkers' own seeds stay as the env's), resetting walkers whose episodes end, and count the
    transitions of the target index. The batch is reset first and left mid-episode."""
    batch = getattr(env_or_batch, "batch", env_or_batch)
    if batch.task.continuous:
        raise ValueError("env_or_batch is continuous: expected the discrete walker (4 actions)")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise ValueError(f"steps={steps!r} is not allowed: expected an integer >= 1")
    rng = np.random.default_rng(seed)
    n, size = batch.num_envs, NUM_STATES + 1
    counts = np.zeros((size, 4, size), dtype=np.int64)
    reward_sum = np.zeros((size, 4))
    agree = 0
    batch.reset()
    for _ in range(steps):
        state = batch.state.copy()
        action = rng.integers(4, size=n)
        result = batch.step(action)
        following = np.where(result.terminated, FALLEN, result.state)
        np.add.at(counts, (state, action, following), 1)
        np.add.at(reward_sum, (state, action), result.reward)
        agree += int((measured_states(batch.physics.qpos) == result.state).sum())
        done = result.terminated | result.truncated
        if done.any():
            batch.reset(np.flatnonzero(done))
    return TransitionCounts(counts, reward_sum, agree / (steps * n))


def finite_mdp_from_counts(counts: TransitionCounts, start_state: int = 0) -> FiniteMDP:
    """The maximum-likelihood model of ``counts``: P(s'|s,a) = n(s,a,s') / n(s,a) and R(s,a) the
    mean reward. A pair (s, a) never tried (every action of the both-legs-up states, which end
    in a fall before they are observed) gets a self-loop with reward 0: a neutral guess, worth
    0 for ever, that policy iteration takes only where everything seen is worse (and those
    states are entered only by falling). State 16, FALLEN, is terminal."""
    tried = counts.counts.sum(axis=2)
    P = np.zeros(counts.counts.shape)
    seen = tried > 0
    P[seen] = counts.counts[seen] / tried[seen][:, None]
    unseen_s, unseen_a = np.nonzero(~seen)
    P[unseen_s, unseen_a, unseen_s] = 1.0
    R = np.where(seen, counts.reward_sum / np.maximum(tried, 1), 0.0)
    terminal = np.zeros(NUM_STATES + 1, dtype=bool)
    terminal[FALLEN] = True
    return FiniteMDP(
        P,
        R,
        terminal=terminal,
        start=start_state,
        state_labels=[*map(str, range(NUM_STATES)), "fallen"],
        action_labels=list(ACTION_NAMES),
    )


def estimate_finite_mdp(env_or_batch: Any, steps: int, seed: int | None = 0) -> FiniteMDP:
    """The 16-state abstraction (plus FALLEN) estimated from ``steps`` random actions of every
    walker of ``env_or_batch``: :func:`count_transitions` then :func:`finite_mdp_from_counts`."""
    batch = getattr(env_or_batch, "batch", env_or_batch)
    counts = count_transitions(batch, steps, seed)
    return finite_mdp_from_counts(counts, batch.task.start_state)


def gait_cycle(mdp: FiniteMDP, policy: np.ndarray, start: int = 0) -> tuple[list[int], list[int]]:
    """Follow ``policy`` [S] from ``start`` through the most likely next states until a state
    repeats: (the states before the cycle, the cycle), e.g. ([0], [1, 2, 3, 7, 4, 8, 12, 13])."""
    path, state = [], int(start)
    while state not in path:
        path.append(state)
        if mdp.terminal[state]:
            return path, []
        state = int(np.argmax(mdp.P[state, int(policy[state])]))
    first = path.index(state)
    return path[:first], path[first:]
