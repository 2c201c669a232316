"""The 4x4 grid world of Sutton and Barto's Example 4.1, as in the course slides
"Reinforcement learning"."""

from __future__ import annotations

import numpy as np

from .finite import FiniteMDP

SIDE = 4
"""The grid is SIDE x SIDE, states numbered row-major 0..15."""
STEP_REWARD = -1.0
"""Reward of every step until a goal corner is reached."""
TERMINAL_STATES = (0, SIDE * SIDE - 1)
"""The two goal corners."""
MOVES = {0: (-1, 0), 1: (0, 1), 2: (1, 0), 3: (0, -1)}
"""Action -> (row, column) change: 0 up, 1 right, 2 down, 3 left."""


class GridWorld(FiniteMDP):
    """The 4x4 grid world with two goal corners.

    ## Description
    The agent moves on a 4x4 grid; the top-left and bottom-right corners are goals. A move off
    the grid leaves the state unchanged.

         0  1  2  3
         4  5  6  7
         8  9 10 11
        12 13 14 15

    ## Action Space
    ``Discrete(4)``: 0 up, 1 right, 2 down, 3 left.

    ## Observation Space
    The state index 0..15, row-major (index, or one-hot in the TorchRL env).

    ## Rewards
    -1 per step from a non-goal state; 0 from a goal, where the episode ends. Undiscounted, the
    optimal values are minus the number of steps to the nearer corner, and the uniform random
    policy's values are Sutton and Barto's (0 -14 -20 -22 / -14 -18 -20 -20 / ...).

    ## Starting State
    Uniform over the 14 non-goal states, or ``start_state``.

    ## Episode End
    Terminated after acting in a goal corner (it pays 0); no time limit of its own.

    ## Arguments
    - ``start_state``: a fixed start state 0..15, or None for uniform over non-goal states.
    """

    def __init__(self, start_state: int | None = None):
        n = SIDE * SIDE
        P = np.zeros((n, len(MOVES), n))
        for s in range(n):
            row, col = divmod(s, SIDE)
            for action, (dr, dc) in MOVES.items():
                r, c = row + dr, col + dc
                inside = 0 <= r < SIDE and 0 <= c < SIDE
                P[s, action, r * SIDE + c if inside else s] = 1.0
        terminal = np.isin(np.arange(n), TERMINAL_STATES)
        R = np.where(terminal[:, None], 0.0, STEP_REWARD) * np.ones((n, len(MOVES)))
        if start_state is not None and start_state not in range(n):
            raise ValueError(f"start_state={start_state!r}; allowed: a state 0..{n - 1} or None")
        super().__init__(
            P,
            R,
            terminal=terminal,
            start=start_state,
            action_labels=["up", "right", "down", "left"],
        )

    grid_shape = (SIDE, SIDE)
