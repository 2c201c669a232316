"""Batched MuJoCo stepping: N walkers advanced in one call into MuJoCo's C code.

:class:`WalkerPhysics` owns one :class:`mujoco.batch.Batch` of N simulations of walker.xml (as
``envs/lander/physics.py`` does for the lander): each walker's whole integration state
(positions, velocities, servo targets and the solver's warm start) is a row of ``Batch.state``,
and one :meth:`WalkerPhysics.step` is one ``Batch.step`` call of ``frame_skip`` physics steps
with the targets held, on a persistent thread pool that the calling thread joins. The ground's
friction and the bodies' masses differ per walker (``Batch.expand``), written at each reset.
Everything around the call is vectorized numpy over the batch.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
from mujoco import batch as mujoco_batch

MODEL_PATH = Path(__file__).with_name("walker.xml")
#: A walker's state row (``Batch.state``): time, qpos, qvel, warm start, ctrl, applied forces.
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
#: Walkers per thread: below this a hand-off to the pool costs more than a second thread gains
#: (the lander's measured figure; a walker step costs about as much as a lander step).
MIN_WALKERS_PER_THREAD = 16
#: Servos, in the order of walker.xml's <actuator> block and of the lecture's actions:
#: 0 right up/down, 1 right back/forward, 2 left up/down, 3 left back/forward.
ACTUATORS = ("right_lift", "right_hip", "left_lift", "left_hip")
#: Joints, in qpos (and qvel) order.
JOINTS = (
    "x",
    "z",
    "pitch",
    "right_hip",
    "right_lift",
    "right_ankle",
    "left_hip",
    "left_lift",
    "left_ankle",
)
X, Z, PITCH, RIGHT_HIP, RIGHT_LIFT, RIGHT_ANKLE, LEFT_HIP, LEFT_LIFT, LEFT_ANKLE = range(9)
#: The qpos columns each servo drives (ACTUATORS order).
SERVO_JOINTS = np.array([RIGHT_LIFT, RIGHT_HIP, LEFT_LIFT, LEFT_HIP])
#: Foot touch sensors, in sensordata order (right, left).
SENSORS = ("right_foot", "left_foot")
#: Bodies whose masses vary per walker (all but the world), in body id order.
BODIES = (
    "torso",
    "right_thigh",
    "right_shin",
    "right_foot",
    "left_thigh",
    "left_shin",
    "left_foot",
)


def load_model(visual: bool) -> mujoco.MjModel:
    """walker.xml compiled for stepping (``visual=False``: the visual-only geoms, floor marks
    and the eye, are discarded) or for rendering (everything)."""
    spec = mujoco.MjSpec.from_file(str(MODEL_PATH))
    spec.compiler.discardvisual = not visual
    return spec.compile()


def default_num_threads(num_envs: int) -> int:
    """Threads for ``num_envs`` walkers (the caller included): one per core, or only the calling
    thread for small batches."""
    cores = os.cpu_count() or 1
    return max(1, min(cores, num_envs // MIN_WALKERS_PER_THREAD))


class WalkerPhysics:
    """N MuJoCo walkers stepped together by a ``mujoco.batch.Batch`` on a thread pool.

    Args:
        num_envs: number of walkers N.
        control_dt: seconds per control step; ``frame_skip = control_dt / timestep``.
        num_threads: threads that step the walkers, the calling thread included; ``None`` picks
            :func:`default_num_threads`, 0 or 1 steps on the calling thread alone.
    """

    def __init__(self, num_envs: int, control_dt: float, num_threads: int | None = None) -> None:
        model = load_model(visual=False)
        frame_skip = round(control_dt / model.opt.timestep)
        if frame_skip < 1 or abs(frame_skip * model.opt.timestep - control_dt) > 1e-9:
            raise ValueError(
                f"control_dt={control_dt} is not allowed: expected a multiple of the timestep "
                f"{model.opt.timestep}"
            )
        # The tasks read qpos, controls and sensors by column: check that walker.xml still
        # lays them out so.
        if [int(model.joint(name).qposadr[0]) for name in JOINTS] != list(range(len(JOINTS))):
            raise ValueError(f"walker.xml must define the joints {JOINTS} in this order")
        if [model.actuator(name).id for name in ACTUATORS] != list(range(len(ACTUATORS))):
            raise ValueError(f"walker.xml must define the actuators {ACTUATORS} in this order")
        if [int(model.sensor(name).adr[0]) for name in SENSORS] != list(range(len(SENSORS))):
            raise ValueError(f"walker.xml must define the sensors {SENSORS} in this order")
        if [model.body(name).id for name in BODIES] != list(range(1, model.nbody)):
            raise ValueError(f"walker.xml must define the bodies {BODIES} in this order")
        self.model = model
        self.num_envs = num_envs
        self.frame_skip = frame_skip
        self.control_dt = control_dt
        # Geometry the tasks need (read from the model, so that walker.xml is the one source).
        #: Hip axis to ankle axis of a fully extended leg (m).
        self.leg_length = float(-model.body("right_shin").pos[2])
        #: Radius and half length of a foot capsule (m); the ankle sits on the capsule's axis.
        self.foot_radius = float(model.geom("right_foot").size[0])
        self.foot_half_length = float(model.geom("right_foot").size[1])
        #: Stop of the lift joint (0: fully extended) and the largest retraction (m).
        self.lift_range = tuple(float(v) for v in model.jnt_range[model.joint("right_lift").id])
        self.total_mass = float(model.body("torso").subtreemass[0])
        self.floor_geom = model.geom("floor").id
        self.nominal_friction = float(model.geom_friction[self.floor_geom, 0])
        self.nominal_mass = model.body_mass[1:].copy()
        self.nominal_inertia = model.body_inertia[1:].copy()
        threads = default_num_threads(num_envs) if num_threads is None else num_threads
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
            raise ValueError(f"num_threads={threads!r} is not allowed: expected an integer >= 0")
        self.num_threads = max(threads, 1)
        self.nq, self.nv, self.nu = model.nq, model.nv, model.nu
        self.nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        # A new walker's state row: the model's defaults (time 0, cold warm start, no targets).
        self._initial_state = np.empty(self.nstate)
        mujoco.mj_getState(model, mujoco.MjData(model), self._initial_state, STATE_SPEC)
        self._batch = batch = mujoco_batch.Batch(model, num_envs, nthread=self.num_threads)
        #: (N, nstate) state rows of the walkers (``STATE_SPEC``), live: the batch steps them.
        self.state = batch.state
        self.state[:] = self._initial_state
        self._ctrl = batch.bind("ctrl")
        self._touch = batch.bind("sensordata")
        row = self.state[0]
        if (
            batch.bind("qpos")[0].ctypes.data != row[1:].ctypes.data
            or batch.bind("qvel")[0].ctypes.data != row[1 + self.nq :].ctypes.data
        ):
            raise ValueError("MuJoCo's state rows no longer start with time, qpos, qvel")
        self._friction = batch.expand("geom_friction")
        self._mass = batch.expand("body_mass")
        self._inertia = batch.expand("body_inertia")

    # ------------------------------------------------------------------ state access
    # The state row is [time, qpos, qvel, warm start, ctrl, ...] (checked above).
    @property
    def qpos(self) -> np.ndarray:
        """(N, nq) current positions, columns ``JOINTS`` (a view)."""
        return self.state[:, 1 : 1 + self.nq]

    @property
    def qvel(self) -> np.ndarray:
        """(N, nv) current velocities, columns ``JOINTS`` (a view)."""
        return self.state[:, 1 + self.nq : 1 + self.nq + self.nv]

    @property
    def ctrl(self) -> np.ndarray:
        """(N, nu) current servo targets, columns ``ACTUATORS`` (a view)."""
        return self._ctrl

    @property
    def friction(self) -> np.ndarray:
        """(N,) each walker's sliding friction with its ground (a copy)."""
        return self._friction[:, self.floor_geom, 0].copy()

    @property
    def masses(self) -> np.ndarray:
        """(N, len(BODIES)) each walker's body masses in kg (a copy)."""
        return self._mass[:, 1:].copy()

    @property
    def warnings(self) -> int:
        """MuJoCo warnings raised in the walkers' simulations so far (0 in a sound run)."""
        return int(self._batch.warning[..., 1].sum())

    def set_state(
        self, index: np.ndarray, qpos: np.ndarray, qvel: np.ndarray, ctrl: np.ndarray
    ) -> None:
        """Place walkers ``index`` at ``qpos`` (k, nq) with velocities ``qvel`` (k, nv) and servo
        targets ``ctrl`` (k, nu); their time restarts at 0 with a cold solver warm start."""
        self.state[index] = self._initial_state
        self.qpos[index] = qpos
        self.qvel[index] = qvel
        self._ctrl[index] = ctrl

    def set_variation(
        self, index: np.ndarray, friction: np.ndarray, mass_scale: np.ndarray
    ) -> None:
        """Give walkers ``index`` the ground friction ``friction`` (k,) and body masses (and
        inertias) of ``mass_scale`` (k, len(BODIES)) times the nominal ones."""
        self._friction[index, self.floor_geom, 0] = friction
        self._mass[index, 1:] = self.nominal_mass * mass_scale
        self._inertia[index, 1:] = self.nominal_inertia * mass_scale[:, :, None]
        # mj_setConst derives the constraint solver's scaling (and the subtree masses) from the
        # masses: without it a heavier walker would keep the nominal one's.
        self._batch.set_const(index)

    # ------------------------------------------------------------------ stepping
    def step(self, ctrl: np.ndarray) -> np.ndarray:
        """Advance every walker one control step with servo targets ``ctrl`` (N, nu), held over
        the ``frame_skip`` physics steps; returns the feet's ground contacts (N, 2) bool
        (right, left) at the end of the step."""
        self._ctrl[:] = ctrl
        self._batch.step(nstep=self.frame_skip)
        # Touch sensors read normal forces, never negative: a positive value means contact.
        return self._touch > 0.0

    def model_of(self, index: int) -> mujoco.MjModel:
        """A copy of walker ``index``'s model (its own friction and masses)."""
        return self._batch.get_model(index)

    def close(self) -> None:
        """Shut the thread pool down (idempotent); the last states stay readable."""
        if self._batch is not None:
            # The batch lives as long as any view of its memory: keep copies, drop the views.
            self.state = self.state.copy()
            self._ctrl = self._ctrl.copy()
            self._touch = self._touch.copy()
            self._friction = self._friction.copy()
            self._mass = self._mass.copy()
            self._inertia = self._inertia.copy()
            self._batch = None
