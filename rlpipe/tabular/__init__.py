"""Dynamic programming and tabular learning on finite worlds, and their runs.

``dp``: the solvers on a world's own model (policy evaluation by sweeps or an exact solve, value
iteration, Q-value iteration, policy iteration); ``learners``: model-free learners that act only
through the env interface (first-visit Monte Carlo control, TD(0), Q-learning, Sarsa,
Sarsa(lambda)); ``runs``: both as rlpipe experiments (their training loops, the policies their
checkpoints hold, the tables printed as the texts number the states).

May import: rlpipe.run, rlpipe.config, rlpipe.envs. The solvers and the learners are public API
(the README's ``from rlpipe.tabular import value_iteration``).
"""

from .dp import (
    TabularResult,
    as_distribution,
    greedy,
    policy_evaluation,
    policy_iteration,
    q_from_v,
    q_value_iteration,
    uniform_policy,
    value_iteration,
)
from .learners import (
    LEARNERS,
    TD0,
    MonteCarloControl,
    QLearning,
    Sarsa,
    SarsaLambda,
    TabularLearner,
    make_learner,
)

__all__ = [
    "LEARNERS",
    "TD0",
    "MonteCarloControl",
    "QLearning",
    "Sarsa",
    "SarsaLambda",
    "TabularLearner",
    "TabularResult",
    "as_distribution",
    "greedy",
    "make_learner",
    "policy_evaluation",
    "policy_iteration",
    "q_from_v",
    "q_value_iteration",
    "uniform_policy",
    "value_iteration",
]
