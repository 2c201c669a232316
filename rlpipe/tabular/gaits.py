"""The walker's gaits: the cycle a policy walks on a 16-state model, the lecture's gait, and why
policy iteration on the model estimated from the physical walker walks the same cycle or another.

The Cartoon Walker's fixed model (envs/cartoon_walker.py) gives policy iteration the lecture's
gait 1 2 3 7 4 8 12 13; on the MuJoCo walker the same solver runs on the model estimated from
random actions (rlpipe.run.worlds.estimated_world). ``compare`` puts the two side by side in
the estimated model (what each earns per action there, and where the estimated rewards depart
from the cartoon's); how each walks in physics is measured on test episodes by the run
(rlpipe.tabular.runs).
"""

from __future__ import annotations

import numpy as np

from rlpipe.envs import CartoonWalker, FiniteMDP
from rlpipe.envs.cartoon_walker import TOGGLES
from rlpipe.envs.walker import gait_cycle
from rlpipe.envs.walker.abstraction import FALLEN

from .dp import policy_evaluation, policy_iteration

LECTURE_GAIT = (1, 2, 3, 7, 4, 8, 12, 13)
"""The Cartoon Walker's gait (policy iteration on its model at gamma 0.9, from state 0)."""
REWARD_GAP = 5.0
"""An estimated R(s, a) this far from the cartoon's counts as a reason the gaits differ (the
cartoon pays only +10, 0 and -10)."""


def lecture_policy(gamma: float) -> np.ndarray:
    """The Cartoon Walker's optimal policy [16], policy iteration on its own model: in the
    physical walker it walks the lecture's gait (the 16-state index moves as the cartoon's)."""
    return policy_iteration(CartoonWalker(), gamma).policy


def same_cycle(first, second) -> bool:
    """Whether two cycles are the same states in the same order (from any state of it)."""
    first, second = list(first), list(second)
    if len(first) != len(second) or not first:
        return False
    return any(second == first[k:] + first[:k] for k in range(len(first)))


def _padded(policy: np.ndarray, mdp: FiniteMDP) -> np.ndarray:
    """A 16-state policy on the estimated model's 17 states (the fall is terminal: any action)."""
    out = np.zeros(mdp.n_states, dtype=np.int64)
    out[: len(policy)] = policy
    return out


def _reward_per_action(mdp: FiniteMDP, policy: np.ndarray, cycle) -> float:
    return float(np.mean([mdp.expected_reward[s, policy[s]] for s in cycle]))


def _departures(mdp: FiniteMDP, policy: np.ndarray, cycle) -> list[str]:
    """The steps of ``cycle`` whose estimated reward is REWARD_GAP or more from the cartoon's."""
    cartoon = CartoonWalker()
    lines = []
    for s in cycle:
        a = int(policy[s])
        estimated, fixed = mdp.expected_reward[s, a], cartoon.expected_reward[s, a]
        if abs(estimated - fixed) >= REWARD_GAP:
            lines.append(
                f"    {s} -({mdp.action_labels[a]})-> {s ^ TOGGLES[a]}: the cartoon pays "
                f"{fixed:+.0f}, the physics {estimated:+.1f} (falls {mdp.P[s, a, FALLEN]:.0%})"
            )
    return lines


def compare(mdp: FiniteMDP, policy: np.ndarray, gamma: float) -> tuple[list[str], dict]:
    """The gait ``policy`` walks on the estimated ``mdp`` from its start, beside the lecture's:
    printable lines and summary figures (``gait/*``)."""
    start = int(np.argmax(mdp.start))
    policy = np.asarray(policy)
    way_in, cycle = gait_cycle(mdp, policy, start)
    lecture = _padded(lecture_policy(gamma), mdp)
    lecture_values = policy_evaluation(mdp, lecture, gamma, method="exact").V
    values = policy_evaluation(mdp, policy, gamma, method="exact").V
    same = same_cycle(cycle, LECTURE_GAIT)
    figures = {
        "gait/model": [int(s) for s in cycle],
        "gait/model_way_in": [int(s) for s in way_in],
        "gait/lecture": list(LECTURE_GAIT),
        "gait/same_cycle": same,
        "gait/model_reward_per_action": _reward_per_action(mdp, policy, cycle) if cycle else 0.0,
        "gait/lecture_reward_per_action": _reward_per_action(mdp, lecture, LECTURE_GAIT),
        "gait/model_value": float(values[start]),
        "gait/lecture_value": float(lecture_values[start]),
    }
    shown = " ".join(map(str, cycle)) if cycle else "none (it falls)"
    way = " ".join(map(str, way_in)) if way_in else "none"
    lines = [
        f"learned-model gait: {shown} (from state {start}; the way into the cycle: {way})",
        f"the Cartoon Walker's gait: {' '.join(map(str, LECTURE_GAIT))}: "
        + ("the same cycle" if same else "another cycle"),
    ]
    if not same:
        lines += [
            f"  why not: in the estimated model the learned gait earns "
            f"{figures['gait/model_reward_per_action']:.2f} per action and the lecture's "
            f"{figures['gait/lecture_reward_per_action']:.2f} (V({start}) "
            f"{figures['gait/model_value']:.1f} against {figures['gait/lecture_value']:.1f} at "
            f"gamma {gamma}); policy iteration takes the larger. The 16-state index hides where "
            "the feet and the torso are, so R(s, a) is the mean over random-action contexts.",
            "  the learned gait's steps the cartoon pays otherwise:",
            *(_departures(mdp, policy, cycle) or ["    none"]),
            "  the lecture gait's steps the physics pays otherwise:",
            *(_departures(mdp, lecture, LECTURE_GAIT) or ["    none"]),
        ]
    return lines, figures
