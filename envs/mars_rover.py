"""The 6-state Mars rover of the lecture notes "Reinforcement Learning Introduction"."""

from __future__ import annotations

import numpy as np

from .finite import FiniteMDP

STATE_REWARDS = (100.0, 0.0, 0.0, 0.0, 0.0, 40.0)
"""R(s) for the texts' states 1..6: the reward of the state the rover is in."""
TERMINAL_STATES = (1, 6)
"""The texts' terminal states (numbered 1..6)."""
DEFAULT_START = 4
"""The texts' start state (numbered 1..6)."""
LEFT, RIGHT = 0, 1


class MarsRover(FiniteMDP):
    """The Mars rover on a line of six states.

    ## Description
    The rover sits in one of six states in a row and moves one state left or right per step.
    State 1 (a rewarding sample site) and state 6 (a lesser one) end the episode.

        state:   1    2    3    4    5    6
        R(s):   100   0    0    0    0   40

    ## Action Space
    ``Discrete(2)``: 0 = left, 1 = right.

    ## Observation Space
    The state: array index 0..5 is the texts' state 1..6 (index, or one-hot in the TorchRL env).

    ## Rewards
    The reward of the state the rover is in, R(s), paid when acting in s (the lecture's
    convention). A terminal state pays its reward once and ends the episode, so
    Q(terminal, a) = R(terminal). With gamma = 0.5 the optimal Q-table is the lecture's:
    Q(s, left) = 100, 50, 25, 12.5, 6.25, 40 and Q(s, right) = 100, 12.5, 6.25, 10, 20, 40.

    ## Starting State
    The texts' state 4 unless ``start_state`` says otherwise.

    ## Episode End
    Terminated after acting in state 1 or 6; no time limit of its own (the registered
    Gymnasium env and rlpipe's env factory add one).

    ## Arguments
    - ``misstep_prob``: probability that the rover moves the other way (the lecture's stochastic
      environment uses 0.1).
    - ``start_state``: the start state in the texts' numbering 1..6.
    """

    def __init__(self, misstep_prob: float = 0.0, start_state: int = DEFAULT_START):
        if not 0.0 <= float(misstep_prob) <= 1.0:
            raise ValueError(f"misstep_prob={misstep_prob!r}; allowed: a probability in [0, 1]")
        n = len(STATE_REWARDS)
        if start_state not in range(1, n + 1):
            raise ValueError(f"start_state={start_state!r}; allowed: a state 1..{n}")
        P = np.zeros((n, 2, n))
        for s in range(n):
            if s + 1 in TERMINAL_STATES:
                P[s, :, s] = 1.0  # never used: acting in a terminal state ends the episode
                continue
            for action, step in ((LEFT, -1), (RIGHT, +1)):
                P[s, action, s + step] += 1.0 - misstep_prob
                P[s, action, s - step] += misstep_prob
        R = np.broadcast_to(np.asarray(STATE_REWARDS)[:, None], (n, 2))
        terminal = np.isin(np.arange(1, n + 1), TERMINAL_STATES)
        super().__init__(
            P,
            R,
            terminal=terminal,
            start=start_state - 1,
            state_labels=[str(s) for s in range(1, n + 1)],
            action_labels=["left", "right"],
        )
        self.misstep_prob = float(misstep_prob)
