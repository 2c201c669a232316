"""rlpipe's MuJoCo walker: the lecture's 16-state Cartoon Walker rebuilt as physics.

Public names: :class:`WalkerEnv` (batched TorchRL env), :class:`WalkerGymEnv` (Gymnasium env),
:class:`WalkTask` (actions, observations, rewards, falls), and the abstraction's
:func:`estimate_finite_mdp` (a FiniteMDP of the 16 leg states estimated from rollouts) with
:func:`gait_cycle` (the cycle a policy walks in it).
"""

from .abstraction import estimate_finite_mdp, gait_cycle
from .env import WalkerEnv
from .gym_env import WalkerGymEnv
from .task import WalkTask

#: Gymnasium ids -> constructor keyword arguments. The env truncates at ``max_steps`` itself, so
#: the registrations carry no ``max_episode_steps`` (no second TimeLimit).
GYM_IDS = {
    "rlpipe/Walker-v0": {},
    "rlpipe/WalkerContinuous-v0": {"continuous": True},
}


def register_gym_ids() -> None:
    """Register :data:`GYM_IDS` with Gymnasium (idempotent)."""
    import gymnasium

    for gym_id, kwargs in GYM_IDS.items():
        if gym_id not in gymnasium.registry:
            gymnasium.register(
                id=gym_id, entry_point="rlpipe.envs.walker.gym_env:WalkerGymEnv", kwargs=kwargs
            )


__all__ = [
    "GYM_IDS",
    "WalkTask",
    "WalkerEnv",
    "WalkerGymEnv",
    "estimate_finite_mdp",
    "gait_cycle",
    "register_gym_ids",
]
