"""FiniteMDP: a finite Markov decision process given by its arrays.

The same arrays drive dynamic programming (``rlpipe.tabular``) and the simulators built from them
(``FiniteEnv`` for TorchRL, ``FiniteGymEnv`` for Gymnasium), so a solver and a learner see exactly
one world.

Conventions (those of the lecture notes "Reinforcement Learning Introduction"):

- Acting in state s with action a moves to s' ~ P[s, a, :] and yields R[s, a, s'].
- A terminal state yields its reward once and ends the episode: acting in a terminal state t
  returns the expected reward R[t, a] and ``terminated = True``. Hence Q(t, a) = R(t, a), and a
  world whose terminal states reward 0 (the grid world) has the textbook V(t) = 0.
- ``action_mask[s, a] = False`` marks an action that is not available in s; its Q is -inf.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

PROBABILITY_TOLERANCE = 1e-6
"""How far a row of P may sum from 1 (float rounding of hand-written tables)."""


class FiniteMDP:
    """A finite MDP: transition probabilities P[s, a, s'], rewards, terminal states, action mask.

    Arguments:
        P: float [S, A, S'], each row of an allowed action sums to 1.
        R: float [S, A, S'] (reward of the transition) or [S, A] (its expected reward).
        terminal: bool [S]; default none.
        action_mask: bool [S, A], False = not available; default all available.
        start: a start-state distribution [S] or a state index; default uniform over the
            non-terminal states.
        state_labels: how the texts name the states (for tables); default 0..S-1.
        action_labels: names of the actions.
    """

    def __init__(
        self,
        P,
        R,
        terminal=None,
        action_mask=None,
        start=None,
        state_labels: Sequence[str] | None = None,
        action_labels: Sequence[str] | None = None,
    ):
        P = _float_array("P", P)
        if P.ndim != 3 or P.shape[0] != P.shape[2] or 0 in P.shape:
            raise ValueError(f"P has shape {P.shape}; allowed: [S, A, S] with S, A >= 1")
        n_states, n_actions, _ = P.shape
        self.action_mask = self._mask(action_mask, n_states, n_actions)
        self.terminal = self._terminal(terminal, n_states)
        if (P < 0).any():
            s, a, t = np.argwhere(P < 0)[0]
            raise ValueError(f"P[{s}, {a}, {t}] = {P[s, a, t]}; allowed: probabilities >= 0")
        sums = P.sum(axis=2)
        bad = self.action_mask & (np.abs(sums - 1.0) > PROBABILITY_TOLERANCE)
        if bad.any():
            s, a = np.argwhere(bad)[0]
            raise ValueError(
                f"P[{s}, {a}, :] sums to {sums[s, a]:.6g}; allowed: rows of "
                "allowed actions sum to 1"
            )
        self.P = P
        R = _float_array("R", R)
        if R.shape == (n_states, n_actions):
            R = np.repeat(R[:, :, None], n_states, axis=2)
        if R.shape != P.shape:
            raise ValueError(
                f"R has shape {R.shape}; allowed: {P.shape} or {(n_states, n_actions)}"
            )
        self.R = R
        self.start = self._start(start, n_states)
        self.state_labels = [str(s) for s in (state_labels or range(n_states))]
        self.action_labels = [str(a) for a in (action_labels or range(n_actions))]
        if len(self.state_labels) != n_states or len(self.action_labels) != n_actions:
            raise ValueError("state_labels / action_labels: allowed one label per state / action")

    @property
    def n_states(self) -> int:
        return self.P.shape[0]

    @property
    def n_actions(self) -> int:
        return self.P.shape[1]

    @property
    def expected_reward(self) -> np.ndarray:
        """r(s, a) = sum_s' P[s, a, s'] R[s, a, s'], [S, A]."""
        return (self.P * self.R).sum(axis=2)

    def torchrl_env(self, num_envs: int = 1, observation: str = "one_hot", seed=None, **kw):
        """A batched TorchRL env stepping this MDP (see ``FiniteEnv``)."""
        from .finite_env import FiniteEnv

        return FiniteEnv(self, num_envs=num_envs, observation=observation, seed=seed, **kw)

    def gym_env(self, observation: str = "index", render_mode: str | None = None):
        """A Gymnasium env stepping this MDP (see ``FiniteGymEnv``)."""
        from .finite_env import FiniteGymEnv

        return FiniteGymEnv(self, observation=observation, render_mode=render_mode)

    @staticmethod
    def _mask(action_mask, n_states: int, n_actions: int) -> np.ndarray:
        if action_mask is None:
            return np.ones((n_states, n_actions), dtype=bool)
        mask = np.asarray(action_mask)
        if mask.shape != (n_states, n_actions) or mask.dtype != bool:
            raise ValueError(
                f"action_mask has shape {mask.shape} and dtype {mask.dtype}; "
                f"allowed: bool {(n_states, n_actions)}"
            )
        if not mask.any(axis=1).all():
            s = int(np.argwhere(~mask.any(axis=1))[0, 0])
            raise ValueError(f"action_mask[{s}] allows no action; allowed: at least one per state")
        return mask

    @staticmethod
    def _terminal(terminal, n_states: int) -> np.ndarray:
        if terminal is None:
            return np.zeros(n_states, dtype=bool)
        terminal = np.asarray(terminal)
        if terminal.shape != (n_states,) or terminal.dtype != bool:
            raise ValueError(
                f"terminal has shape {terminal.shape} and dtype {terminal.dtype}; "
                f"allowed: bool [{n_states}]"
            )
        return terminal

    def _start(self, start, n_states: int) -> np.ndarray:
        if start is None:
            if self.terminal.all():
                raise ValueError("every state is terminal; allowed: an explicit start")
            dist = (~self.terminal).astype(float)
            return dist / dist.sum()
        if np.isscalar(start):
            if not float(start).is_integer() or not 0 <= int(start) < n_states:
                raise ValueError(f"start={start!r}; allowed: a state index in [0, {n_states})")
            dist = np.zeros(n_states)
            dist[int(start)] = 1.0
            return dist
        dist = _float_array("start", start)
        if dist.shape != (n_states,) or (dist < 0).any() or abs(dist.sum() - 1) > 1e-6:
            raise ValueError(
                f"start has shape {dist.shape} / sum {dist.sum():.6g}; allowed: "
                f"a distribution over the {n_states} states or a state index"
            )
        return dist


def _float_array(name: str, value) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} is not numeric; allowed: a float array") from None
    if not np.isfinite(array).all():
        raise ValueError(f"{name} holds NaN or inf; allowed: finite numbers")
    return array
