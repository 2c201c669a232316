"""The 16-state Cartoon Walker of the course slides "Reinforcement learning".

State s = 4 * L + R, where R is the right (white) leg and L the left (grey) leg, each in one of
four positions; the walker faces right (forward = to the right)::

    position 0 back, down    1 back, up    2 forward, up    3 forward, down
                  |              \\              /               |
                 /|             __\\            /__              |\\
                / |                                           | \\
               (foot on the ground in 0 and 3; lifted in 1 and 2)

    states (rows: left leg L, columns: right leg R)
                  R=0 back,down  R=1 back,up  R=2 fwd,up  R=3 fwd,down
    L=0 back,down       0             1            2            3
    L=1 back,up         4             5*           6*           7
    L=2 fwd,up          8             9*          10*          11
    L=3 fwd,down       12            13           14           15

    * both legs up: the "really bad" states (the walker falls).

Action 0 moves the right leg up/down, 1 the right leg backward/forward, 2 the left leg up/down,
3 the left leg backward/forward: ``next = s XOR (1, 3, 4, 12)[a]``.
"""

from __future__ import annotations

import numpy as np

from .finite import FiniteMDP

TOGGLES = (1, 3, 4, 12)
"""Action a flips these bits of the state: right leg up/down, right back/forward, left ..."""
STROKE_REWARD = 10.0
"""A forward stroke: the leg on the ground pushes back while the other leg is up."""
FALL_PENALTY = -10.0
"""Lifting the only supporting leg, pushing the supporting leg forward while the other is up,
or dragging a foot along the ground while both feet are down."""
_S, _F = STROKE_REWARD, FALL_PENALTY
REWARDS = np.array(
    [
        [0, _F, 0, _F],
        [0, 0, _F, _F],
        [0, 0, _F, _F],
        [0, _F, 0, _F],
        [_F, _F, 0, 0],
        [0, _F, 0, _F],
        [0, _F, 0, _F],
        [_F, _S, 0, 0],
        [_F, _F, 0, 0],
        [0, _F, 0, _F],
        [0, _F, 0, _F],
        [_F, _S, 0, 0],
        [0, _F, 0, _F],
        [0, 0, _F, _S],
        [0, 0, _F, _S],
        [0, _F, 0, _F],
    ]
)
"""rew[s][a]: the reward the issue fixes for the lab (which left it to the student)."""
BAD_STATES = (5, 6, 9, 10)
"""Both legs up."""
DEFAULT_START = 0


def transitions() -> np.ndarray:
    """trans[s][a] = s XOR TOGGLES[a], the original lab's table."""
    return np.array([[s ^ t for t in TOGGLES] for s in range(16)])


class CartoonWalker(FiniteMDP):
    """The two-legged cartoon walker.

    ## Description
    A walker with two legs, each back or forward and up or down, learns to walk forward.
    See the module docstring for the picture of its 16 states.

    ## Action Space
    ``Discrete(4)``: 0 right leg up/down, 1 right leg backward/forward, 2 left leg up/down,
    3 left leg backward/forward.

    ## Observation Space
    The state index 0..15, s = 4 * L + R (index, or one-hot in the TorchRL env).

    ## Rewards
    +10 for a forward stroke, -10 for a fall or a drag (``REWARDS``), 0 otherwise. Policy
    iteration at gamma 0.9 finds the gait 1, 2, 3, 7, 4, 8, 12, 13 (two strokes per 8 steps).

    ## Starting State
    State 0 (both legs back and down) unless ``start_state`` says otherwise.

    ## Episode End
    Never terminated; truncated by the time limit (100 steps in the registered env and in
    rlpipe's experiments).

    ## Arguments
    - ``start_state``: the start state 0..15.
    """

    def __init__(self, start_state: int = DEFAULT_START):
        if start_state not in range(16):
            raise ValueError(f"start_state={start_state!r}; allowed: a state 0..15")
        trans = transitions()
        P = np.zeros((16, 4, 16))
        P[np.arange(16)[:, None], np.arange(4)[None, :], trans] = 1.0
        super().__init__(
            P,
            REWARDS,
            start=start_state,
            action_labels=["right up/down", "right back/fwd", "left up/down", "left back/fwd"],
        )
