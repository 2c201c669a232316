"""The lander's tasks, one class each: rewards with named components, episode ends, success.

* :class:`~.land.LandTask` (``"land"``): Gymnasium's LunarLander-v3 on the MuJoCo lander.
* :class:`~.direct_landing.DirectLandingTask` (``"direct_landing"``) and
  :class:`~.stable_control.StableControlTask` (``"stable_control"``): the student paper's two
  tasks in its 500 x 500 px scene, mapped onto the model at 1 px = 0.04 unit (:mod:`.paper`).

The shared types (:class:`~.task_base.LanderState`, the command columns,
:class:`~.task_base.Outcome`) and the base class live in :mod:`.task_base`.
"""

from __future__ import annotations

from .direct_landing import DirectLandingTask
from .land import LandTask
from .stable_control import StableControlTask
from .task_base import LanderState, LanderTask, Outcome

#: Task name -> task class.
LANDER_TASKS: dict[str, type[LanderTask]] = {
    LandTask.name: LandTask,
    DirectLandingTask.name: DirectLandingTask,
    StableControlTask.name: StableControlTask,
}

__all__ = [
    "LANDER_TASKS",
    "DirectLandingTask",
    "LandTask",
    "LanderState",
    "LanderTask",
    "Outcome",
    "StableControlTask",
]
