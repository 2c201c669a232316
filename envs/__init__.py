"""rlpipe's environments: finite MDPs, the MuJoCo lunar lander and the MuJoCo walker.

Every world is a batched TorchRL ``EnvBase`` and is registered with Gymnasium under
``rlpipe/<Name>-v<k>`` when this package is imported.
"""

from .cartoon_walker import CartoonWalker
from .finite import FiniteMDP
from .finite_env import FiniteEnv, FiniteGymEnv
from .grid_world import GridWorld
from .mars_rover import MarsRover
from .registration import FINITE_WORLDS, register_finite_worlds

register_finite_worlds()

__all__ = [
    "FINITE_WORLDS",
    "CartoonWalker",
    "FiniteEnv",
    "FiniteGymEnv",
    "FiniteMDP",
    "GridWorld",
    "MarsRover",
]

# ---- lander (envs/lander/): exports and Gymnasium ids ----
from .lander import LANDER_TASKS, LanderEnv, LanderGymEnv, heuristic_action  # noqa: E402
from .lander import register_gym_ids as _register_lander_gym_ids  # noqa: E402

_register_lander_gym_ids()
__all__ += ["LANDER_TASKS", "LanderEnv", "LanderGymEnv", "heuristic_action"]
# ---- end lander ----

# ---- walker (envs/walker/): exports and Gymnasium ids ----
from .walker import WalkerEnv, WalkerGymEnv  # noqa: E402
from .walker import register_gym_ids as _register_walker_gym_ids  # noqa: E402

_register_walker_gym_ids()
__all__ += ["WalkerEnv", "WalkerGymEnv"]
# ---- end walker ----
