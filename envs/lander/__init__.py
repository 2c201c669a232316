"""rlpipe's MuJoCo lunar lander: Gymnasium's LunarLander-v3 in MuJoCo, plus the paper's tasks.

Public names: :class:`LanderEnv` (batched TorchRL env), :class:`LanderGymEnv` (Gymnasium env),
:data:`LANDER_TASKS` (task name -> task class) and :func:`heuristic_action` (scripted controllers).
"""

from .env import LanderEnv
from .gym_env import LanderGymEnv
from .heuristic import heuristic_action
from .tasks import LANDER_TASKS

#: Gymnasium ids -> constructor keyword arguments. The env truncates at ``max_steps`` itself, so
#: the registrations carry no ``max_episode_steps`` (no second TimeLimit).
GYM_IDS = {
    "rlpipe/Lander-v0": {"task": "land"},
    "rlpipe/LanderContinuous-v0": {"task": "land", "continuous": True},
    "rlpipe/LanderDirect-v0": {"task": "direct_landing"},
    "rlpipe/LanderStable-v0": {"task": "stable_control"},
}


def register_gym_ids() -> None:
    """Register :data:`GYM_IDS` with Gymnasium (idempotent)."""
    import gymnasium

    for gym_id, kwargs in GYM_IDS.items():
        if gym_id not in gymnasium.registry:
            gymnasium.register(
                id=gym_id, entry_point="rlpipe.envs.lander.gym_env:LanderGymEnv", kwargs=kwargs
            )


__all__ = [
    "GYM_IDS",
    "LANDER_TASKS",
    "LanderEnv",
    "LanderGymEnv",
    "heuristic_action",
    "register_gym_ids",
]
