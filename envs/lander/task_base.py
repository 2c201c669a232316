"""What every lander task shares: the per-step data types and the base class.

A task never touches MuJoCo. :class:`~.core.LanderBatch` steps the physics and hands the task a
:class:`LanderState` of the whole batch; the task turns actions into engine :class:`Commands`, and
states into observations and an :class:`Outcome` (reward components, termination, success). All
methods are vectorized over the N landers of a batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from . import options as opt

#: Fuel: the side engines (and the paper's attitude control) burn this fraction of the main
#: engine's rate, Gymnasium's ratio of their per-frame costs (0.03 / 0.3).
SIDE_FUEL_RATIO = 0.1


@dataclass
class LanderState:
    """N landers after a step (arrays of shape (N,) in model units unless noted)."""

    x: np.ndarray
    z: np.ndarray
    angle: np.ndarray  # counter-clockwise tilt from upright, radians
    vx: np.ndarray
    vz: np.ndarray
    omega: np.ndarray  # counter-clockwise, rad/s
    prev_vx: np.ndarray  # velocity at the start of the step
    prev_vz: np.ndarray
    left_contact: np.ndarray  # bool: the leg touches the ground at the end of the step
    right_contact: np.ndarray
    hull_contact: np.ndarray  # bool: the hull touched the ground during the step
    feet_x: np.ndarray  # (N, 2): x of the left and right foot
    feet_bottom: np.ndarray  # z of the lowest point of the feet

    def subset(self, index: np.ndarray) -> LanderState:
        """The landers ``index`` only."""
        return LanderState(**{key: value[index] for key, value in self.__dict__.items()})


@dataclass
class Commands:
    """Engine commands for N landers, each (N,)."""

    main: np.ndarray  # main throttle in [0, 1]
    side: np.ndarray  # side throttle in [-1, 1]: < 0 fires the left engine, > 0 the right one
    rate: np.ndarray  # turn rate commanded to the attitude servo, rad/s (paper tasks)


@dataclass
class Outcome:
    """A task's verdict on one step: reward components (N,) and termination/success (N,) bool."""

    components: dict[str, np.ndarray]
    terminated: np.ndarray
    success: np.ndarray


class LanderTask:
    """Base class of the tasks: option checks and action validation.

    Subclasses set the class attributes and implement :meth:`bind`, :meth:`draw_start`,
    :meth:`start`, :meth:`step`, :meth:`observation_bounds` and the two action decoders.
    """

    name: ClassVar[str]
    control_dt: ClassVar[float]
    num_actions: ClassVar[int]
    observation_dim: ClassVar[int]
    uneven_terrain: ClassVar[bool]
    engine_dispersion: ClassVar[bool]
    component_names: ClassVar[tuple[str, ...]]
    observation_names: ClassVar[tuple[str, ...]]
    defaults: ClassVar[dict[str, Any]]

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
    def commands(self, action: Any) -> Commands:
        """Validate and decode a batch of actions (raises ValueError on a bad one)."""
        n = self.num_envs
        action = np.asarray(action)
        if self.continuous:
            if action.shape != (n, 2) or action.dtype.kind != "f":
                raise ValueError(
                    f"action must be a float array of shape ({n}, 2), "
                    f"got dtype {action.dtype} and shape {action.shape}"
                )
            if not np.isfinite(action).all() or np.abs(action).max() > 1.0:
                raise ValueError(f"action must be finite and in [-1, 1], got {action.tolist()}")
            return self._continuous_commands(action.astype(np.float64))
        if action.shape != (n,) or action.dtype.kind not in "iu":
            raise ValueError(
                f"action must be an integer array of shape ({n},), "
                f"got dtype {action.dtype} and shape {action.shape}"
            )
        if action.min() < 0 or action.max() >= self.num_actions:
            raise ValueError(f"action must be in 0..{self.num_actions - 1}, got {action.tolist()}")
        return self._discrete_commands(action)

    def _discrete_commands(self, action: np.ndarray) -> Commands:
        raise NotImplementedError

    def _continuous_commands(self, action: np.ndarray) -> Commands:
        raise NotImplementedError

    def fuel_rate(self, commands: Commands) -> np.ndarray:
        """Fuel burnt per second, in seconds of full main-engine burn."""
        return commands.main + SIDE_FUEL_RATIO * np.abs(commands.side)

    # ------------------------------------------------------------ episodes
    def bind(self, total_mass: float) -> dict[str, float]:
        """Learn the lander's mass; return :meth:`~.physics.LanderPhysics.configure` arguments."""
        raise NotImplementedError

    def draw_start(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(qpos, qvel, terrain vertex heights) of a new episode, drawn from ``rng``."""
        raise NotImplementedError

    def start(self, index: np.ndarray, state: LanderState) -> np.ndarray:
        """Begin the episodes of landers ``index`` (``state`` holds just them); their obs."""
        raise NotImplementedError

    def step(
        self, state: LanderState, commands: Commands, at_time_limit: np.ndarray
    ) -> tuple[np.ndarray, Outcome]:
        """Observation (N, observation_dim) float32 and the :class:`Outcome` of a step."""
        raise NotImplementedError

    def observation_bounds(self) -> np.ndarray:
        """Symmetric bound of each observation entry (float32, for Gymnasium's Box)."""
        raise NotImplementedError
