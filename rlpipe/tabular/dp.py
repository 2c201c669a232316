"""Dynamic programming on a finite MDP's own arrays.

Every solver takes anything that exposes ``P`` [S, A, S'], ``expected_reward`` [S, A],
``terminal`` [S] and ``action_mask`` [S, A] (a ``rlpipe.envs.FiniteMDP``) and returns a
``TabularResult`` with ``V`` [S], ``Q`` [S, A] (masked actions -inf), ``policy`` [S] and
``iterations``. A terminal state pays its reward once and ends the episode (see FiniteMDP), so
Q(t, a) = r(t, a) and nothing is bootstrapped beyond it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rlpipe.config import RlpipeError


@dataclass
class TabularResult:
    V: np.ndarray
    Q: np.ndarray
    policy: np.ndarray
    iterations: int
    deltas: list[float] = field(default_factory=list)
    """Largest value change of each sweep (the learning curve of a DP run)."""
    history: list[np.ndarray] = field(default_factory=list)
    """V after each sweep, when asked for (Sutton and Barto's Figure 4.1)."""


def q_from_v(mdp, V: np.ndarray, gamma: float) -> np.ndarray:
    """One Bellman backup: Q(s, a) = r(s, a) + gamma [s not terminal] sum_s' P V(s')."""
    cont = (~mdp.terminal).astype(float)[:, None]
    Q = mdp.expected_reward + gamma * cont * (mdp.P @ V)
    return np.where(mdp.action_mask, Q, -np.inf)


def greedy(Q: np.ndarray) -> np.ndarray:
    """The greedy policy; ties go to the lowest action index."""
    return np.argmax(Q, axis=1)


def as_distribution(mdp, policy) -> np.ndarray:
    """A policy as [S, A] probabilities, from [S] actions or [S, A] probabilities."""
    policy = np.asarray(policy)
    if policy.shape == (mdp.n_states,):
        dist = np.zeros((mdp.n_states, mdp.n_actions))
        dist[np.arange(mdp.n_states), policy.astype(int)] = 1.0
        policy = dist
    if policy.shape != (mdp.n_states, mdp.n_actions):
        raise RlpipeError(
            f"policy has shape {policy.shape}; allowed: [{mdp.n_states}] actions "
            f"or [{mdp.n_states}, {mdp.n_actions}] probabilities"
        )
    if (policy[~mdp.action_mask] > 0).any():
        raise RlpipeError("policy gives probability to a masked action; allowed: zero there")
    if not np.allclose(policy.sum(axis=1), 1.0):
        raise RlpipeError("policy rows do not sum to 1; allowed: a distribution per state")
    return policy


def uniform_policy(mdp) -> np.ndarray:
    """The uniform random policy over the allowed actions, [S, A]."""
    mask = mdp.action_mask.astype(float)
    return mask / mask.sum(axis=1, keepdims=True)


def policy_evaluation(
    mdp,
    policy,
    gamma: float,
    method: str = "sweep",
    tol: float = 1e-10,
    max_iterations: int = 100_000,
    record: bool = False,
) -> TabularResult:
    """V of a fixed policy: synchronous sweeps V_{k+1} = r_pi + gamma P_pi V_k, or the exact
    linear solve (I - gamma P_pi) V = r_pi with terminal rows cut."""
    pi = as_distribution(mdp, policy)
    r_pi = (pi * mdp.expected_reward).sum(axis=1)
    cont = (~mdp.terminal).astype(float)[:, None]
    P_pi = cont * np.einsum("sa,sat->st", pi, mdp.P)
    if method == "exact":
        matrix = np.eye(mdp.n_states) - gamma * P_pi
        if np.linalg.matrix_rank(matrix) < mdp.n_states:
            raise RlpipeError(
                "the policy's values are infinite (it never ends and gamma = 1); "
                "allowed: gamma < 1 or a policy that reaches a terminal state"
            )
        V = np.linalg.solve(matrix, r_pi)
        return _result(mdp, V, gamma, iterations=1)
    if method != "sweep":
        raise RlpipeError(f"method={method!r}; allowed: sweep or exact")
    V = np.zeros(mdp.n_states)
    history, deltas = ([V.copy()] if record else []), []
    for _ in range(max_iterations):
        new = r_pi + gamma * P_pi @ V
        deltas.append(float(np.abs(new - V).max()))
        V = new
        if record:
            history.append(V.copy())
        if deltas[-1] < tol:
            break
    return _result(mdp, V, gamma, iterations=len(deltas), deltas=deltas, history=history)


def value_iteration(
    mdp, gamma: float, tol: float = 1e-10, max_iterations: int = 100_000
) -> TabularResult:
    """V_{k+1}(s) = max_a [r(s, a) + gamma sum_s' P V_k(s')] until the largest change < tol."""
    V = np.zeros(mdp.n_states)
    deltas = []
    for _ in range(max_iterations):
        new = q_from_v(mdp, V, gamma).max(axis=1)
        deltas.append(float(np.abs(new - V).max()))
        V = new
        if deltas[-1] < tol:
            break
    return _result(mdp, V, gamma, iterations=len(deltas), deltas=deltas)


def q_value_iteration(
    mdp, gamma: float, tol: float = 1e-10, max_iterations: int = 100_000
) -> TabularResult:
    """The lecture's Bellman equation on Q: Q(s, a) = R(s) + gamma E[max_a' Q(s', a')]."""
    Q = np.where(mdp.action_mask, 0.0, -np.inf)
    cont = (~mdp.terminal).astype(float)[:, None]
    deltas = []
    for _ in range(max_iterations):
        new = mdp.expected_reward + gamma * cont * (mdp.P @ Q.max(axis=1))
        new = np.where(mdp.action_mask, new, -np.inf)
        finite = mdp.action_mask
        deltas.append(float(np.abs(new[finite] - Q[finite]).max()))
        Q = new
        if deltas[-1] < tol:
            break
    return TabularResult(
        V=Q.max(axis=1), Q=Q, policy=greedy(Q), iterations=len(deltas), deltas=deltas
    )


def policy_iteration(
    mdp,
    gamma: float,
    evaluation_sweeps: int | None = 1,
    tol: float = 1e-10,
    max_iterations: int = 100_000,
) -> TabularResult:
    """The lecture's switch: improve the policy greedily on U_k, then evaluate it.

    ``evaluation_sweeps=1`` is the lecture's code (one in-place sweep per improvement, Gauss-
    Seidel); ``None`` evaluates each policy exactly (Howard's policy iteration). Stops when the
    policy is stable and the values have converged.
    """
    V = np.zeros(mdp.n_states)
    policy = greedy(q_from_v(mdp, V, gamma))
    deltas = []
    for _ in range(max_iterations):
        policy_next = greedy(q_from_v(mdp, V, gamma))
        stable = np.array_equal(policy_next, policy) and bool(deltas)
        policy = policy_next
        old = V.copy()
        if evaluation_sweeps is None:
            V = policy_evaluation(mdp, policy, gamma, method="exact").V
        else:
            for _ in range(evaluation_sweeps):
                for s in range(mdp.n_states):
                    a = policy[s]
                    nxt = 0.0 if mdp.terminal[s] else mdp.P[s, a] @ V
                    V[s] = mdp.expected_reward[s, a] + gamma * nxt
        deltas.append(float(np.abs(V - old).max()))
        if stable and deltas[-1] < tol:
            break
    return _result(mdp, V, gamma, iterations=len(deltas), deltas=deltas, policy=policy)


def _result(mdp, V, gamma, iterations, deltas=(), history=(), policy=None) -> TabularResult:
    Q = q_from_v(mdp, V, gamma)
    return TabularResult(
        V=V,
        Q=Q,
        policy=greedy(Q) if policy is None else policy,
        iterations=iterations,
        deltas=list(deltas),
        history=list(history),
    )
