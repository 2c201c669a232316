"""Batched MuJoCo stepping: N landers advanced in one call into MuJoCo's C code.

:class:`LanderPhysics` owns one :class:`mujoco.batch.Batch` of N simulations of lander.xml: one
model whose terrain geoms have per-lander values (``Batch.expand``, so each lander gets its own
seeded ground), one MjData per thread, and each lander's whole integration state (positions,
velocities, controls and the constraint solver's warm start) as a row of ``Batch.state``. One
:meth:`step` is one ``Batch.rollout`` call of ``nstep = frame_skip`` physics steps with the
controls held, on a persistent thread pool that the calling thread joins. All per-step work
around that call is vectorized numpy over the batch.

Why ``mujoco.batch`` and not ``mujoco.rollout`` (which the env used first): a rollout call starts
every trajectory from a state vector without the warm start (its state output cannot return it),
so each control step's solver started cold, and the calling thread slept while the pool worked.
The batch keeps the warm start in the state rows, so every lander steps exactly as one MjData
stepped on and on, and the caller is one of the threads: 1.3 to 1.6x the physics steps per second
at N = 256 in three runs (bench/results.md, lander_env, "Stepping engine"). At N = 1 a batch call
costs a few microseconds more (0.8x the physics alone), under 3 % of an env step there.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np
from mujoco import batch as mujoco_batch

from . import terrain
from .geometry import LanderGeometry
from .impacts import RECORDS as IMPACT_RECORDS
from .impacts import STATE as IMPACT_STATE
from .impacts import ImpactTracker
from .model import ACTUATORS, JOINTS, LOOSE_BOUNDS, SENSORS, load_model, settled_legs
from .model import MODEL_PATH as MODEL_PATH
from .model import terrain_geom_ids as terrain_geom_ids

#: A lander's state row (``Batch.state``): time, qpos, qvel, warm start, ctrl, applied forces.
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
#: Landers per thread: below 2 x 16 the hand-off to the pool (and, on a shared machine, waiting
#: for the second core) costs more than a second thread gains, so small batches step on the
#: calling thread (bench/bench_lander_env.py, "Threads for small batches").
MIN_LANDERS_PER_THREAD = 16
#: The model fields that differ between landers: the terrain boxes' placement, size and
#: bounding volumes (written by :meth:`LanderPhysics.set_terrain`).
TERRAIN_FIELDS = ("geom_pos", "geom_quat", "geom_size", "geom_aabb", "geom_rbound")


def default_num_threads(num_envs: int) -> int:
    """Threads for ``num_envs`` landers (the caller included): one per core, or only the calling
    thread for small batches."""
    cores = os.cpu_count() or 1
    return max(1, min(cores, num_envs // MIN_LANDERS_PER_THREAD))


class LanderPhysics:
    """N MuJoCo landers stepped together by a ``mujoco.batch.Batch`` on a thread pool.

    Args:
        num_envs: number of landers N.
        control_dt: seconds per control step; ``frame_skip = control_dt / timestep``.
        gravity: vertical gravity in model units (negative is down).
        num_threads: threads that step the landers, the calling thread included; ``None`` picks
            :func:`default_num_threads`, 0 or 1 steps on the calling thread alone.
        timestep: physics timestep in seconds; ``None`` keeps lander.xml's (0.01). Only for
            measuring the timestep's effect (bench/bench_lander_env.py).
        track_impacts: record every physics step's touch sensors and state, and keep each
            lander's first ground contact of a control step in :attr:`impacts` (the paper's
            tasks: a few percent of a step's time, bench/results.md).
    """

    def __init__(
        self,
        num_envs: int,
        control_dt: float,
        gravity: float,
        num_threads: int | None = None,
        timestep: float | None = None,
        track_impacts: bool = False,
    ) -> None:
        base = load_model(visual=False)
        if timestep is not None:
            base.opt.timestep = timestep
        frame_skip = round(control_dt / base.opt.timestep)
        if frame_skip < 1 or abs(frame_skip * base.opt.timestep - control_dt) > 1e-9:
            raise ValueError(
                f"control_dt={control_dt} must be a multiple of the timestep {base.opt.timestep}"
            )
        base.opt.gravity[:] = (0.0, 0.0, gravity)
        self.model = base
        self.num_envs = num_envs
        self.frame_skip = frame_skip
        self.control_dt = control_dt
        self.actuator = {name: base.actuator(name).id for name in ACTUATORS}
        # The tasks read qpos as (x, z, angle, left leg, right leg) and the touch sensors as
        # (hull, left leg, right leg): check that lander.xml still lays them out so.
        if [int(base.joint(name).qposadr[0]) for name in JOINTS] != list(range(len(JOINTS))):
            raise ValueError(f"lander.xml must define the joints {JOINTS} in this order")
        if [int(base.sensor(name).adr[0]) for name in SENSORS] != list(range(len(SENSORS))):
            raise ValueError(f"lander.xml must define the sensors {SENSORS} in this order")
        self.total_mass = float(base.body("hull").subtreemass[0])
        #: Feet and body velocities from q (the tasks' kinematics, without an MjData).
        self.geometry = LanderGeometry(base)
        self.feet = self.geometry.feet
        self.terrain_geoms = terrain_geom_ids(base)
        self.terrain_vertices = terrain.TERRAIN_VERTICES
        #: (N, 11) vertex heights of each lander's current ground.
        self.terrain_heights = np.zeros((num_envs, terrain.TERRAIN_VERTICES))
        threads = default_num_threads(num_envs) if num_threads is None else num_threads
        if not isinstance(threads, int) or threads < 0:
            raise ValueError(f"num_threads={threads!r} is not allowed: expected an integer >= 0")
        self.num_threads = max(threads, 1)
        #: Terrain boxes get bounding volumes of their own size at each reset (set_terrain);
        #: False keeps LOOSE_BOUNDS (the benchmark's comparison: same contacts, more pairs).
        self.tight_bounds = True
        self.leg_rest = settled_legs(base)
        self.nstate = mujoco.mj_stateSize(base, STATE_SPEC)
        self.nq, self.nv, self.nu = base.nq, base.nv, base.nu
        # A new lander's state row: the model's defaults (time 0, cold warm start, no controls).
        self._initial_state = np.empty(self.nstate)
        mujoco.mj_getState(base, mujoco.MjData(base), self._initial_state, STATE_SPEC)
        self._previous_velocity = np.zeros((num_envs, 2))
        self._records: dict[str | int, np.ndarray] = {
            "sensordata": np.zeros((num_envs, frame_skip, base.nsensordata)),
            IMPACT_STATE: np.zeros((num_envs, frame_skip, base.nq + base.nv)),
        }
        self._hull_body = base.body("hull").id
        #: Each lander's first ground contact of the last control step (:mod:`.impacts`), when
        #: ``track_impacts``; None otherwise (the land task needs none).
        self.impacts = ImpactTracker(num_envs, base.nq) if track_impacts else None
        self._batch: mujoco_batch.Batch | None = None
        self.configure()

    def configure(
        self,
        main_force: float | None = None,
        side_force: float | None = None,
        attitude_gain: float | None = None,
        attitude_torque: float | None = None,
    ) -> None:
        """Set engine forces (N), the attitude servo's gain (N m s) and torque bound (N m).

        ``None`` keeps lander.xml's value. Call before the first reset: it rebuilds the batch (the
        landers' states and grounds) from the base model.
        """
        base = self.model
        main, lateral = self.actuator["main_engine"], self.actuator["main_engine_lateral"]
        if main_force is not None:
            base.actuator_gear[main, 2] = main_force
            base.actuator_gear[lateral, 0] = main_force
        if side_force is not None:
            for name in ("left_engine", "right_engine"):
                base.actuator_gear[self.actuator[name], 2] = side_force
        attitude = self.actuator["attitude"]
        if attitude_gain is not None:
            # A velocity actuator: force = gain * ctrl - gain * qvel.
            base.actuator_gainprm[attitude, 0] = attitude_gain
            base.actuator_biasprm[attitude, 2] = -attitude_gain
        if attitude_torque is not None:
            base.actuator_forcerange[attitude] = (-attitude_torque, attitude_torque)
        self._batch = batch = mujoco_batch.Batch(base, self.num_envs, nthread=self.num_threads)
        #: (N, nstate) state rows of the landers (``STATE_SPEC``), live: the batch steps them.
        self.state = batch.state
        self.state[:] = self._initial_state
        self._ctrl = batch.bind("ctrl")
        self._xfrc = batch.bind("xfrc_applied")
        # qpos and qvel follow the time entry, one after the other (the q property's view).
        row = self.state[0]
        if (
            batch.bind("qpos")[0].ctypes.data != row[1:].ctypes.data
            or batch.bind("qvel")[0].ctypes.data != row[1 + self.nq :].ctypes.data
        ):
            raise ValueError("MuJoCo's state rows no longer start with time, qpos, qvel")
        # Per-lander terrain: views of the expanded fields' terrain rows (consecutive ids), so
        # that a reset writes through them without looking the arrays up again.
        first = int(self.terrain_geoms[0])
        rows = slice(first, first + len(self.terrain_geoms))
        if not np.array_equal(self.terrain_geoms, np.arange(rows.start, rows.stop)):
            raise ValueError("lander.xml must declare terrain_0 ... terrain_7 one after another")
        self.terrain_fields = {name: batch.expand(name)[:, rows] for name in TERRAIN_FIELDS}

    # ------------------------------------------------------------------ state access
    # The state row is [time, qpos, qvel, warm start, ...] (checked by configure).
    @property
    def qpos(self) -> np.ndarray:
        """(N, nq) current positions: x, z, angle, left leg, right leg (a view)."""
        return self.state[:, 1 : 1 + self.nq]

    @property
    def qvel(self) -> np.ndarray:
        """(N, nv) current velocities (a view)."""
        return self.state[:, 1 + self.nq : 1 + self.nq + self.nv]

    @property
    def q(self) -> np.ndarray:
        """(N, nq + nv) current positions then velocities (a view)."""
        return self.state[:, 1 : 1 + self.nq + self.nv]

    @property
    def previous_velocity(self) -> np.ndarray:
        """(N, 2) vx, vz before the last :meth:`step`."""
        return self._previous_velocity

    @property
    def warnings(self) -> int:
        """MuJoCo warnings raised in the landers' simulations so far (instabilities and the
        like; 0 in a sound run)."""
        return int(self._batch.warning[..., 1].sum())

    def set_state(self, index: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Place landers ``index`` at ``qpos`` (k, nq) with velocities ``qvel`` (k, nv); their
        time restarts at 0, with no controls and a cold solver warm start."""
        self.state[index] = self._initial_state
        self.qpos[index] = qpos
        self.qvel[index] = qvel

    def set_terrain(self, index: np.ndarray, heights: np.ndarray) -> None:
        """Give landers ``index`` the grounds of vertex ``heights`` (k, 11), see :mod:`.terrain`."""
        self.terrain_heights[index] = heights
        pos, quat, size = terrain.segment_boxes(heights)
        # Each box's own bounding volumes (a box's local AABB is its half sizes, centred; its
        # bounding sphere the half diagonal), not load_model's loose ones that hold any terrain:
        # the collision broadphase then skips lander-terrain pairs that cannot touch.
        bounds = size if self.tight_bounds else np.broadcast_to(LOOSE_BOUNDS, size.shape)
        fields = self.terrain_fields
        fields["geom_pos"][index] = pos
        fields["geom_quat"][index] = quat
        fields["geom_size"][index] = size
        fields["geom_aabb"][index, :, 3:] = bounds
        fields["geom_rbound"][index] = np.linalg.norm(bounds, axis=-1)

    # ------------------------------------------------------------------ stepping
    def step(self, ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance every lander one control step with actuator controls ``ctrl`` (N, nu), held
        over the ``frame_skip`` physics steps. Returns the ground contacts: legs (N, 2) bool at
        the end of the step (left, right) and hull (N,) bool, touched during any physics step.
        With ``track_impacts``, :attr:`impacts` then holds each lander's first contact."""
        np.copyto(self._previous_velocity, self.qvel[:, :2])
        self._ctrl[:] = ctrl
        if self.impacts is None:
            self._batch.rollout(self.frame_skip, record=("sensordata",), out=self._records)
        else:
            self.impacts.begin(self.q)
            self._batch.rollout(self.frame_skip, record=IMPACT_RECORDS, out=self._records)
            self.impacts.update(self._records, self.q)
        touch = self._records["sensordata"]
        # Touch sensors read normal forces, never negative: a positive sum means some contact.
        return touch[:, -1, 1:] > 0.0, np.add.reduce(touch[:, :, 0], axis=1) > 0.0

    def push(self, index: np.ndarray, force: np.ndarray) -> None:
        """Step landers ``index`` alone one control step, engines off, with ``force`` (k, 2): N
        along x and z on the hull's centre of mass (Box2D's ApplyForceToCenter for one step);
        the other landers do not move."""
        hull = self._hull_body
        self._xfrc[index, hull, 0] = force[:, 0]
        self._xfrc[index, hull, 2] = force[:, 1]
        self._batch.step(ids=index, nstep=self.frame_skip)
        self._xfrc[index, hull] = 0.0

    def rollout_open_loop(self, controls: np.ndarray) -> np.ndarray:
        """Step every lander ``T`` physics steps with ``controls`` (N, T, nu) in ONE batch call,
        without returning to Python between control steps (the benchmark's measure of the
        physics alone); returns the touch sensors (N, T, nsensordata)."""
        steps = controls.shape[1]
        return self._batch.rollout(steps, controls, record=("sensordata",))["sensordata"]

    def model_of(self, index: int) -> mujoco.MjModel:
        """A copy of lander ``index``'s model (its own terrain), for any ``mj_`` function."""
        return self._batch.get_model(index)

    def close(self) -> None:
        """Shut the thread pool down (idempotent); the last states stay readable."""
        if self._batch is not None:
            # The batch lives as long as any view of its memory: keep copies, drop the views.
            self.state = self.state.copy()
            self._ctrl = self._xfrc = None
            self.terrain_fields = {}
            self._batch = None
