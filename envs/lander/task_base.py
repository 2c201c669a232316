"""What every lander task shares: the per-step data types and the base class.

A task never touches MuJoCo. :class:`~.core.LanderBatch` steps the physics and hands the task a
:class:`LanderState` of the whole batch; the task decodes actions into engine commands (an (N, 4)
array, columns :data:`MAIN`, :data:`LEFT`, :data:`RIGHT`, :data:`RATE`) and turns states into
observations and an :class:`Outcome`. Everything is vectorized over the N landers, with few and
large numpy operations: at small N the per-operation overhead, not the arithmetic, is the cost.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from . import options as opt
from .geometry import ANGLE as ANGLE
from .geometry import NQ, LanderGeometry
from .geometry import OMEGA as OMEGA
from .geometry import VX as VX
from .geometry import VZ as VZ
from .geometry import X as X
from .geometry import Z as Z

#: Columns of a command array: main throttle [0, 1], left and right engine throttles [0, 1],
#: turn rate commanded to the attitude servo (rad/s, counter-clockwise; paper tasks).
MAIN, LEFT, RIGHT, RATE = range(4)
NUM_COMMANDS = 4
#: Fuel: the side engines (and the paper's attitude control) burn this fraction of the main
#: engine's rate, Gymnasium's ratio of their per-frame costs (0.03 / 0.3).
SIDE_FUEL_RATIO = 0.1


def lookup_actions(table: np.ndarray, action: np.ndarray) -> np.ndarray:
    """Rows of ``table`` for integer actions, ValueError for any action outside the table."""
    # take() raises for actions past the end (and is the cheapest gather at small N); negative
    # actions would count from the end, so they are refused first.
    if action.min() < 0:
        raise ValueError(f"action must be in 0..{len(table) - 1}, got {action.tolist()}")
    try:
        return table.take(action, axis=0)
    except IndexError:
        raise ValueError(f"action must be in 0..{len(table) - 1}, got {action.tolist()}") from None


#: Columns of a lander's generalized coordinates q = (qpos, qvel): positions x, z, angle
#: (counter-clockwise from upright), left leg, right leg, then their velocities in that order
#: (defined in .geometry, re-exported here for the tasks).


@dataclass
class LanderState:
    """N landers after a step, in model units (views into the physics state: read, never keep)."""

    q: np.ndarray  # (N, 10): qpos then qvel, columns as X ... OMEGA above
    prev_velocity: np.ndarray  # (N, 2): vx, vz at the start of the step
    legs: np.ndarray  # (N, 2) bool: left / right leg touches the ground at the end of the step
    hull: np.ndarray  # (N,) bool: the hull touched the ground during the step
    geometry: LanderGeometry = field(repr=False)
    #: The step's first ground contact, for the tasks that ask the physics to track impacts
    #: (``LanderTask.track_impacts``), else None: ``touched`` (N,) bool, any part in any physics
    #: step; ``impact`` the LanderState just before that contact (for the landers not touched,
    #: the state after the step), whose ``legs`` and ``hull`` are the parts touching in it.
    touched: np.ndarray | None = None
    impact: LanderState | None = field(default=None, repr=False)
    _feet: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    @property
    def qpos(self) -> np.ndarray:
        """(N, 5): x, z, angle, left leg, right leg."""
        return self.q[:, :NQ]

    @property
    def qvel(self) -> np.ndarray:
        """(N, 5): vx, vz, angular velocity, leg rates."""
        return self.q[:, NQ:]

    def feet(self) -> tuple[np.ndarray, np.ndarray]:
        """x of both feet (N, 2) and the height of their lowest point (N,), computed on demand."""
        if self._feet is None:
            self._feet = self.geometry.feet(self.qpos)
        return self._feet

    def body_speeds(self) -> tuple[np.ndarray, np.ndarray]:
        """Linear and angular speeds (N, 3) of hull, left leg, right leg (centres of mass)."""
        return self.geometry.body_speeds(self.q)


@dataclass
class Outcome:
    """A task's verdict on one step: reward components (N, C) float32 in ``component_names``
    order, terminated (N,) and success (N,) bool."""

    components: np.ndarray
    terminated: np.ndarray
    success: np.ndarray


class LanderTask:
    """Base class of the tasks: option checks, action validation and decoding.

    Subclasses set the class attributes (``action_table`` maps each discrete action to a row of
    commands) and implement :meth:`_check_gravity`, :meth:`_continuous_commands`, :meth:`bind`,
    :meth:`draw_start`, :meth:`start`, :meth:`step` and :meth:`observation_bounds`.
    """

    name: ClassVar[str]
    control_dt: ClassVar[float]
    observation_dim: ClassVar[int]
    uneven_terrain: ClassVar[bool]
    engine_dispersion: ClassVar[bool]
    component_names: ClassVar[tuple[str, ...]]
    observation_names: ClassVar[tuple[str, ...]]
    action_names: ClassVar[tuple[str, ...]]
    action_table: ClassVar[np.ndarray]  # (num_actions, NUM_COMMANDS)
    defaults: ClassVar[dict[str, Any]]
    #: The step's first ground contact and the state before it reach the task (LanderState's
    #: ``touched`` and ``impact``): the physics then records every physics step.
    track_impacts: ClassVar[bool] = False
    #: Which ends reach the learner as truncations: "time_limit" (the others terminate), "none"
    #: or "all" (the paper's tasks take it as an option, see paper_readings).
    truncated_ends: str = "time_limit"

    def __init__(self, num_envs: int, continuous: bool = False, **options: Any) -> None:
        opt.check_known(self.name, options, tuple(self.defaults))
        values = {**self.defaults, **options}
        self.num_envs = opt.check_int("num_envs", num_envs, 1)
        self.continuous = opt.check_bool("continuous", continuous)
        self.max_steps = opt.check_int("max_steps", values["max_steps"], 1)
        self.enable_wind = opt.check_bool("enable_wind", values["enable_wind"])
        # Gymnasium's recommended ranges (it only warns; here they are the allowed ranges).
        self.wind_power = opt.check_real("wind_power", values["wind_power"], 0.0, 20.0)
        self.turbulence_power = opt.check_real(
            "turbulence_power", values["turbulence_power"], 0.0, 2.0
        )
        self.fuel_capacity = opt.check_optional_positive("fuel_capacity", values["fuel_capacity"])
        self.gravity = self._check_gravity(values["gravity"])
        self._configure(values)

    @property
    def num_actions(self) -> int:
        return len(self.action_table)

    def _check_gravity(self, value: Any) -> float:
        """Validate the ``gravity`` option; return it in model units (units/s^2)."""
        raise NotImplementedError

    def _configure(self, values: dict[str, Any]) -> None:
        """Read the task's own options and allocate its per-lander memory."""

    @property
    def options(self) -> dict[str, Any]:
        """The task's option values after validation."""
        return {name: getattr(self, name) for name in self.defaults}

    # ------------------------------------------------------------ actions
    def check_action(self, action: Any) -> np.ndarray:
        """``action`` as a validated array (ValueError naming what is wrong)."""
        n = self.num_envs
        action = np.asarray(action)
        if self.continuous:
            if action.shape != (n, 2) or action.dtype.kind != "f":
                raise ValueError(
                    f"action must be a float array of shape ({n}, 2) in [-1, 1], "
                    f"got dtype {action.dtype} and shape {action.shape}"
                )
            # abs() > 1 is False for NaN, so test "not within" instead.
            if not (np.abs(action) <= 1.0).all():
                raise ValueError(f"action must be finite and in [-1, 1], got {action.tolist()}")
            return action
        if action.shape != (n,) or action.dtype.kind not in "iu":
            raise ValueError(
                f"action must be an integer array of shape ({n},) in 0..{self.num_actions - 1}, "
                f"got dtype {action.dtype} and shape {action.shape}"
            )
        return action  # the range is checked by the table lookup, see lookup_actions()

    def commands(self, action: np.ndarray) -> np.ndarray:
        """(N, NUM_COMMANDS) engine commands of a checked action batch."""
        if self.continuous:
            return self._continuous_commands(action.astype(np.float64))
        return lookup_actions(self.action_table, action)

    def _continuous_commands(self, action: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def fuel_rate(self, commands: np.ndarray) -> np.ndarray:
        """Fuel burnt per second, in seconds of full main-engine burn."""
        return commands[:, MAIN] + SIDE_FUEL_RATIO * (commands[:, LEFT] + commands[:, RIGHT])

    # ------------------------------------------------------------ episodes
    def bind(self, total_mass: float) -> dict[str, float]:
        """Learn the lander's mass; return :meth:`~.physics.LanderPhysics.configure` arguments."""
        raise NotImplementedError

    def draw_start(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(qpos, qvel, terrain vertex heights) of a new episode, drawn from ``rng``."""
        raise NotImplementedError

    def draw_push(self, rng: np.random.Generator) -> np.ndarray | None:
        """A force (x, z in N) on the hull's centre of mass during the episode's first control
        step, which the batch steps before the first observation (Gymnasium's reset does the
        same), drawn from ``rng`` after :meth:`draw_start`; None (the default): no such step."""
        return None

    def start(self, index: np.ndarray, state: LanderState) -> np.ndarray:
        """Begin the episodes of landers ``index`` (``state`` holds just them); their obs."""
        raise NotImplementedError

    def step(
        self, state: LanderState, commands: np.ndarray, at_time_limit: np.ndarray
    ) -> tuple[np.ndarray, Outcome]:
        """Observation (N, observation_dim) float32 and the :class:`Outcome` of a step."""
        raise NotImplementedError

    def observation_bounds(self) -> np.ndarray:
        """Symmetric bound of each observation entry (float32, for Gymnasium's Box)."""
        raise NotImplementedError
