"""Model-free tabular learners: they act only through the env interface and never read P.

Monte Carlo control (first visit, epsilon-soft), TD(0) prediction, Q-learning, Sarsa and
Sarsa(lambda) with accumulating or replacing traces. The env is a batched TorchRL env (its
``"state"`` key is the state index); each step's N transitions are applied one after another, in
env order, so a batch is exactly N sequential experiences.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import torch

from . import dp

ON_POLICY = ("sarsa", "sarsa_lambda", "mc_control")
"""Control methods whose Q converges to that of the epsilon-soft policy they follow."""


@dataclass
class Reference:
    """The DP answer a learner is measured against, computed from the world's model."""

    mdp: object
    gamma: float
    Q_star: np.ndarray
    V_star: np.ndarray
    policy_table: np.ndarray
    """The policy a prediction method follows (TD(0)); the optimal one for control methods."""
    V_followed: np.ndarray | None = None
    """TD(0): the exact values of the policy it follows."""
    epsilon: float | None = None
    """On-policy control: the final epsilon. Its Q converges to that of acting epsilon-greedily
    around its own greedy policy, which DP evaluates exactly (ties among optimal actions make
    the learner's own greedy choice the right one to evaluate)."""

    def target(self, result: dp.TabularResult) -> tuple[np.ndarray, np.ndarray]:
        """(Q, V) the learner's tables should be close to."""
        if self.V_followed is not None:
            return np.full_like(self.Q_star, np.nan), self.V_followed
        if self.epsilon is None:
            return self.Q_star, self.V_star
        pi = epsilon_greedy(self.mdp, np.asarray(result.policy), self.epsilon)
        Q = dp.policy_evaluation(self.mdp, pi, self.gamma, method="exact").Q
        return Q, Q.max(axis=1)


def epsilon_greedy(mdp, policy: np.ndarray, epsilon: float) -> np.ndarray:
    """The [S, A] probabilities of acting epsilon-greedily around ``policy``."""
    probs = epsilon * dp.uniform_policy(mdp)
    probs[np.arange(mdp.n_states), policy] += 1.0 - epsilon
    return probs


def reference(cfg, mdp) -> Reference:
    a = cfg.algo
    opt = dp.value_iteration(mdp, a.gamma)
    ref = Reference(mdp, a.gamma, opt.Q, opt.V, opt.policy)
    if a.name == "td0":
        pi = dp.uniform_policy(mdp) if a.policy == "random" else opt.policy
        ref.policy_table = np.asarray(pi)
        ref.V_followed = dp.policy_evaluation(mdp, pi, a.gamma, method="exact").V
    elif a.name in ON_POLICY:
        ref.epsilon = a.epsilon_end
    return ref


def distance(result: dp.TabularResult, ref: Reference, prefix: str = "train") -> dict:
    """How far the learner is from the DP answer: max |V - V_ref|, max |Q - Q_ref|, and whether
    its greedy policy is optimal (under Q*)."""
    Q_ref, V_ref = ref.target(result)
    out = {f"{prefix}/v_max_error": float(np.abs(result.V - V_ref).max())}
    if np.isfinite(result.Q).any():
        allowed = np.isfinite(Q_ref)
        out[f"{prefix}/q_max_error"] = float(np.abs(result.Q - Q_ref)[allowed].max())
        chosen = ref.Q_star[np.arange(len(result.policy)), result.policy]
        out[f"{prefix}/policy_optimal"] = float(np.all(chosen >= ref.V_star - 1e-6))
    return out


class TabularLearner:
    """Epsilon-greedy acting, step sizes from visit counts, and the learning loop."""

    def __init__(self, cfg, n_states: int, n_actions: int, seed: int = 0):
        self.cfg = cfg
        self.Q = np.zeros((n_states, n_actions))
        self.visits = np.zeros((n_states, n_actions))
        self.rng = np.random.default_rng(seed)

    # ------------------------------------------------------------ acting and step sizes
    def epsilon(self, frames: int) -> float:
        c = self.cfg
        fraction = min(frames / c.epsilon_decay_frames, 1.0)
        return c.epsilon_start + fraction * (c.epsilon_end - c.epsilon_start)

    def act(self, states: np.ndarray, mask: np.ndarray, frames: int) -> np.ndarray:
        noise = self.rng.random(mask.shape)
        q = np.where(mask, self.Q[states], -np.inf)
        greedy = np.argmax(q + noise * 1e-9, axis=1)  # ties broken at random
        random = np.argmax(np.where(mask, noise, -1.0), axis=1)  # uniform over allowed actions
        explore = self.rng.random(len(states)) < self.epsilon(frames)
        return np.where(explore, random, greedy)

    def step_size(self, s: int, a: int) -> float:
        self.visits[s, a] += 1
        return self.cfg.lr / self.visits[s, a] ** self.cfg.lr_exponent

    # ------------------------------------------------------------ the loop
    def learn(
        self, env, total_frames: int, frames: int, log_every: int, ref: Reference
    ) -> Iterator[tuple[int, dict]]:
        """Collect and learn until ``total_frames``; yield (frames, metrics) every log_every."""
        td = env.reset()
        n = env.batch_size[0]
        self.begin(n)
        episode_return = np.zeros(n)
        finished, td_errors, next_log = [], [], (frames // log_every + 1) * log_every
        action = self.act(td["state"].numpy(), td["action_mask"].numpy(), frames)
        while frames < total_frames:
            td.set("action", torch.from_numpy(action))
            td, td_next = env.step_and_maybe_reset(td)
            s, nxt = td["state"].numpy(), td["next", "state"].numpy()
            r = td["next", "reward"].reshape(-1).numpy().astype(np.float64)
            terminated = td["next", "terminated"].reshape(-1).numpy()
            done = td["next", "done"].reshape(-1).numpy()
            frames += n
            a_prime = self.act(nxt, td["next", "action_mask"].numpy(), frames)
            for i in range(n):
                td_errors.append(
                    abs(
                        self.update(
                            i,
                            s[i],
                            action[i],
                            r[i],
                            nxt[i],
                            a_prime[i],
                            bool(terminated[i]),
                            bool(done[i]),
                        )
                    )
                )
            episode_return += r
            finished += episode_return[done].tolist()
            episode_return[done] = 0.0
            restart = self.act(td_next["state"].numpy(), td_next["action_mask"].numpy(), frames)
            action = np.where(done, restart, a_prime)
            td = td_next
            if frames >= next_log or frames >= total_frames:
                next_log += log_every
                metrics = {
                    "train/epsilon": self.epsilon(frames),
                    "train/td_error": float(np.mean(td_errors)) if td_errors else 0.0,
                    "train/episodes": len(finished),
                    **distance(self.result(), ref),
                }
                if finished:
                    metrics["train/episode_return"] = float(np.mean(finished))
                finished, td_errors = [], []
                yield frames, metrics

    def begin(self, n: int) -> None:
        """Per-env memory at the start of learning (traces, episode records)."""

    def update(self, i, s, a, r, s2, a2, terminated, done) -> float:
        raise NotImplementedError

    def result(self) -> dp.TabularResult:
        return dp.TabularResult(
            V=self.Q.max(axis=1), Q=self.Q.copy(), policy=np.argmax(self.Q, axis=1), iterations=0
        )

    def state_dict(self) -> dict:
        return {
            "Q": self.Q.tolist(),
            "visits": self.visits.tolist(),
            "rng": self.rng.bit_generator.state,
        }

    def load_state_dict(self, state: dict) -> None:
        if np.shape(state["Q"]) != self.Q.shape:
            raise ValueError(
                f"a Q-table of shape {np.shape(state['Q'])} for a world of shape {self.Q.shape}"
            )
        self.Q, self.visits = np.array(state["Q"]), np.array(state["visits"])
        self.rng.bit_generator.state = state["rng"]


class QLearning(TabularLearner):
    """Off-policy TD control: Q(s, a) += alpha [r + gamma max_a' Q(s', a') - Q(s, a)]."""

    def update(self, i, s, a, r, s2, a2, terminated, done):
        target = r if terminated else r + self.cfg.gamma * self.Q[s2].max()
        delta = target - self.Q[s, a]
        self.Q[s, a] += self.step_size(s, a) * delta
        return delta


class Sarsa(TabularLearner):
    """On-policy TD control: the target uses the action a' the agent takes next."""

    def update(self, i, s, a, r, s2, a2, terminated, done):
        target = r if terminated else r + self.cfg.gamma * self.Q[s2, a2]
        delta = target - self.Q[s, a]
        self.Q[s, a] += self.step_size(s, a) * delta
        return delta


class SarsaLambda(TabularLearner):
    """Sarsa with eligibility traces E (accumulating: E += 1, replacing: E = 1), decay gamma
    lambda; every traced pair moves by alpha delta E."""

    def begin(self, n):
        self.traces = np.zeros((n, *self.Q.shape))

    def update(self, i, s, a, r, s2, a2, terminated, done):
        c = self.cfg
        target = r if terminated else r + c.gamma * self.Q[s2, a2]
        delta = target - self.Q[s, a]
        trace = self.traces[i]
        trace[s, a] = trace[s, a] + 1.0 if c.trace == "accumulating" else 1.0
        alpha = self.step_size(s, a)
        self.Q += alpha * delta * trace
        trace *= 0.0 if done else c.gamma * c.lambda_
        return delta


class MonteCarloControl(TabularLearner):
    """First-visit Monte Carlo control with an epsilon-soft policy: at an episode's end each
    first visit's return G moves Q(s, a) by alpha (G - Q(s, a))."""

    def begin(self, n):
        self.episodes = [[] for _ in range(n)]

    def update(self, i, s, a, r, s2, a2, terminated, done):
        self.episodes[i].append((s, a, r))
        if not done:
            return 0.0
        g, returns = 0.0, []
        for s_t, a_t, r_t in reversed(self.episodes[i]):
            g = r_t + self.cfg.gamma * g
            returns.append((s_t, a_t, g))
        first = {}
        for s_t, a_t, g_t in returns:  # reversed order: the last write is the first visit
            first[(s_t, a_t)] = g_t
        errors = []
        for (s_t, a_t), g_t in first.items():
            errors.append(g_t - self.Q[s_t, a_t])
            self.Q[s_t, a_t] += self.step_size(s_t, a_t) * errors[-1]
        self.episodes[i] = []
        return float(np.mean(np.abs(errors)))


class TD0(TabularLearner):
    """TD(0) prediction of a fixed policy: V(s) += alpha [r + gamma V(s') - V(s)]."""

    def __init__(self, cfg, n_states, n_actions, seed=0, policy_table=None):
        super().__init__(cfg, n_states, n_actions, seed)
        self.V = np.zeros(n_states)
        self.policy_table = None if policy_table is None else np.asarray(policy_table)

    def act(self, states, mask, frames):
        table = self.policy_table
        if table is None or table.ndim == 1:
            return table[states] if table is not None else np.zeros(len(states), dtype=int)
        u = self.rng.random(len(states))[:, None]
        return np.minimum((u > np.cumsum(table[states], axis=1)).sum(axis=1), table.shape[1] - 1)

    def update(self, i, s, a, r, s2, a2, terminated, done):
        target = r if terminated else r + self.cfg.gamma * self.V[s2]
        delta = target - self.V[s]
        self.visits[s, 0] += 1
        self.V[s] += self.cfg.lr / self.visits[s, 0] ** self.cfg.lr_exponent * delta
        return delta

    def result(self):
        nan = np.full(self.Q.shape, np.nan)
        return dp.TabularResult(
            V=self.V.copy(), Q=nan, policy=np.zeros(len(self.V), int), iterations=0
        )

    def state_dict(self):
        return {
            **super().state_dict(),
            "V": self.V.tolist(),
            "policy_table": None if self.policy_table is None else self.policy_table.tolist(),
        }

    def load_state_dict(self, state):
        super().load_state_dict(state)
        self.V = np.array(state["V"])
        self.policy_table = (
            None if state["policy_table"] is None else np.array(state["policy_table"])
        )


LEARNERS = {
    "q_learning": QLearning,
    "sarsa": Sarsa,
    "sarsa_lambda": SarsaLambda,
    "mc_control": MonteCarloControl,
    "td0": TD0,
}


def make_learner(
    algo_cfg, n_states: int, n_actions: int, seed: int, policy_table=None
) -> TabularLearner:
    """The learner ``algo_cfg.name`` names (TD(0) follows ``policy_table``)."""
    cls = LEARNERS[algo_cfg.name]
    if cls is TD0:
        return TD0(algo_cfg, n_states, n_actions, seed, policy_table=policy_table)
    return cls(algo_cfg, n_states, n_actions, seed)
