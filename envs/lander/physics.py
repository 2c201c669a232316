"""Batched MuJoCo stepping: N landers advanced in one call into MuJoCo's C code.

:class:`LanderPhysics` owns one MjModel per lander (they differ only in their terrain geoms, so
each lander gets its own seeded ground), a persistent :class:`mujoco.rollout.Rollout` thread pool
with one MjData per thread, and preallocated state/control/sensor buffers. One :meth:`step` is one
``Rollout.rollout`` call with ``nstep = frame_skip``: the pool steps every lander ``frame_skip``
physics steps with its controls held, and the last physics state becomes the next initial state.
All per-step work around that call is vectorized numpy over the batch.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from . import terrain

MODEL_PATH = Path(__file__).with_name("lander.xml")
#: The rollout's state vector: time, qpos, qvel, act, ... (everything that evolves).
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
#: The rollout's per-step input: actuator controls only (the terrain lives in each model).
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL
#: Landers per pool thread: below 2 x 32 the hand-off to the pool (and, on a shared machine, waiting
#: for the second core) costs more than a second thread gains, so small batches step on the
#: calling thread (bench/bench_lander_env.py, "Threads for small batches").
MIN_LANDERS_PER_THREAD = 32
#: Actuators, in the order of lander.xml's <actuator> block.
ACTUATORS = (
    "main_engine",
    "main_engine_lateral",
    "left_engine",
    "right_engine",
    "wind",
    "turbulence",
    "attitude",
)
#: Joints, in qpos order.
JOINTS = ("x", "z", "angle", "left_leg", "right_leg")
#: Touch sensors, in sensordata order.
SENSORS = ("hull_touch", "left_leg_touch", "right_leg_touch")


LOOSE_BOUNDS = np.array(
    [terrain.MAX_SEGMENT_HALF_LENGTH, terrain.GROUND_HALF_DEPTH, terrain.SEGMENT_HALF_THICKNESS]
)
"""Half sizes of a terrain box's local AABB that hold any terrain segment (load_model's)."""


def load_model(visual: bool) -> mujoco.MjModel:
    """lander.xml compiled for stepping (``visual=False``: the visual-only geoms are discarded,
    about 20 % less work per physics step) or for rendering (everything)."""
    spec = mujoco.MjSpec.from_file(str(MODEL_PATH))
    spec.compiler.discardvisual = not visual
    model = spec.compile()
    moving = terrain_geom_ids(model)
    if visual:
        moving = np.concatenate([moving, [model.geom(f"terrain_fill_{k}").id for k in range(8)]])
    # Compiled flat, these geoms were flagged as sharing their body's orientation, which makes
    # MuJoCo ignore geom_quat; they are rotated per lander, so clear the flag.
    model.geom_sameframe[moving] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
    # Bounding volumes are compiled from the sizes; make the terrain boxes' hold any terrain, so
    # that they are valid whatever a model's terrain (LanderPhysics.set_terrain then writes each
    # box's own, and the renderer's model keeps these).
    model.geom_aabb[terrain_geom_ids(model), 3:] = LOOSE_BOUNDS
    model.geom_rbound[terrain_geom_ids(model)] = np.linalg.norm(LOOSE_BOUNDS)
    return model


def terrain_geom_ids(model: mujoco.MjModel) -> np.ndarray:
    """Ids of the 8 terrain boxes (see :mod:`.terrain`)."""
    return np.array([model.geom(f"terrain_{k}").id for k in range(len(terrain.TERRAIN_SEGMENTS))])


def default_num_threads(num_envs: int) -> int:
    """Threads for ``num_envs`` landers: one per core, none (calling thread) for small batches."""
    cores = os.cpu_count() or 1
    threads = min(cores, num_envs // MIN_LANDERS_PER_THREAD)
    return threads if threads > 1 else 0


class LanderPhysics:
    """N MuJoCo landers stepped together through a persistent ``mujoco.rollout.Rollout`` pool.

    Args:
        num_envs: number of landers N.
        control_dt: seconds per control step; ``frame_skip = control_dt / timestep``.
        gravity: vertical gravity in model units (negative is down).
        num_threads: rollout threads; ``None`` picks :func:`default_num_threads`, 0 steps on the
            calling thread.
        timestep: physics timestep in seconds; ``None`` keeps lander.xml's (0.01). Only for
            measuring the timestep's effect (bench/bench_lander_env.py).
    """

    def __init__(
        self,
        num_envs: int,
        control_dt: float,
        gravity: float,
        num_threads: int | None = None,
        timestep: float | None = None,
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
        self._init_feet(base)
        self.terrain_geoms = terrain_geom_ids(base)
        self.terrain_vertices = terrain.TERRAIN_VERTICES
        #: (N, 11) vertex heights of each lander's current ground.
        self.terrain_heights = np.zeros((num_envs, terrain.TERRAIN_VERTICES))
        self.models: list[mujoco.MjModel] = []

        threads = default_num_threads(num_envs) if num_threads is None else num_threads
        self.num_threads = threads
        self._pool = rollout.Rollout(nthread=threads)
        #: Landers per pool task in :meth:`step`; None is MuJoCo's default (N / (10 threads)).
        #: Fewer, larger tasks made no measurable difference (bench/results.md, "Pool chunks").
        self.chunk_size: int | None = None
        #: Terrain boxes get bounding volumes of their own size at each reset (set_terrain);
        #: False keeps LOOSE_BOUNDS (the benchmark's comparison: same contacts, more pairs).
        self.tight_bounds = True
        self._datas = [mujoco.MjData(base) for _ in range(max(threads, 1))]

        self.nstate = mujoco.mj_stateSize(base, STATE_SPEC)
        self.nq, self.nv, self.nu = base.nq, base.nv, base.nu
        # The state vector is [time, qpos, qvel, ...]: positions start after the time entry.
        self._qpos = slice(1, 1 + self.nq)
        self._qvel = slice(1 + self.nq, 1 + self.nq + self.nv)
        self._q = slice(1, 1 + self.nq + self.nv)
        reference = mujoco.MjData(base)
        initial = np.empty(self.nstate)
        mujoco.mj_getState(base, reference, initial, STATE_SPEC)
        self.state = np.tile(initial, (num_envs, 1))
        #: The state before the last :meth:`step` (two buffers swapped each step, no copy).
        self.previous_state = self.state.copy()
        self._control = np.zeros((num_envs, frame_skip, self.nu))
        self._state_out = np.empty((num_envs, frame_skip, self.nstate))
        self._sensor_out = np.zeros((num_envs, frame_skip, base.nsensordata))
        self.configure()

    def configure(
        self,
        main_force: float | None = None,
        side_force: float | None = None,
        attitude_gain: float | None = None,
        attitude_torque: float | None = None,
    ) -> None:
        """Set engine forces (N), the attitude servo's gain (N m s) and torque bound (N m).

        ``None`` keeps lander.xml's value. Call before the first reset: it rebuilds the per-lander
        models from the base model.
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
        self.models = [copy.copy(base) for _ in range(self.num_envs)]
        # Views of each model's terrain rows (the boxes have consecutive ids): a reset writes
        # through them without looking the arrays up again.
        first = int(self.terrain_geoms[0])
        rows = slice(first, first + len(self.terrain_geoms))
        if not np.array_equal(self.terrain_geoms, np.arange(rows.start, rows.stop)):
            raise ValueError("lander.xml must declare terrain_0 ... terrain_7 one after another")
        self._terrain_views = [
            (
                model.geom_pos[rows],
                model.geom_quat[rows],
                model.geom_size[rows],
                model.geom_aabb[rows],
                model.geom_rbound[rows],
            )
            for model in self.models
        ]

    def _init_feet(self, model: mujoco.MjModel) -> None:
        """Planar geometry of the legs, read from the model, for :meth:`feet`."""
        hinges, feet, signs = [], [], []
        for side in ("left_leg", "right_leg"):
            geom = model.geom(side)
            axis = np.zeros(3)
            mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, geom.size[1]]), geom.quat)
            ends = [geom.pos + axis, geom.pos - axis]
            foot = min(ends, key=lambda end: end[2])  # the capsule's lower end
            hinges.append(model.body(side).pos[[0, 2]])
            feet.append(foot[[0, 2]])
            # Counter-clockwise (camera view) is a rotation about -y.
            signs.append(-model.joint(side).axis[1])
        self._leg_hinge = np.array(hinges)  # (2, 2) in the hull frame
        self._foot = np.array(feet)  # (2, 2) in the leg frames
        self._leg_sign = np.array(signs)
        self.foot_radius = float(model.geom("left_leg").size[0])

    def feet(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World x of both feet (N, 2) and the height of their lowest point (N,) at qpos ``q``."""
        leg = q[:, 3:5] * self._leg_sign  # (N, 2) counter-clockwise leg angles
        cos_leg, sin_leg = np.cos(leg), np.sin(leg)
        fx, fz = self._foot[:, 0], self._foot[:, 1]
        # Foot in the hull frame: hinge + R(leg) foot.
        hx = self._leg_hinge[:, 0] + cos_leg * fx - sin_leg * fz
        hz = self._leg_hinge[:, 1] + sin_leg * fx + cos_leg * fz
        cos_a, sin_a = np.cos(q[:, 2:3]), np.sin(q[:, 2:3])
        world_x = q[:, 0:1] + cos_a * hx - sin_a * hz
        world_z = q[:, 1:2] + sin_a * hx + cos_a * hz
        return world_x, world_z.min(axis=1) - self.foot_radius

    # ------------------------------------------------------------------ state access
    @property
    def qpos(self) -> np.ndarray:
        """(N, nq) current positions: x, z, angle, left leg, right leg (a view)."""
        return self.state[:, self._qpos]

    @property
    def qvel(self) -> np.ndarray:
        """(N, nv) current velocities (a view)."""
        return self.state[:, self._qvel]

    @property
    def q(self) -> np.ndarray:
        """(N, nq + nv) current positions then velocities (a view)."""
        return self.state[:, self._q]

    @property
    def previous_velocity(self) -> np.ndarray:
        """(N, 2) vx, vz before the last :meth:`step` (a view)."""
        return self.previous_state[:, self._qvel.start : self._qvel.start + 2]

    def set_state(self, index: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Place landers ``index`` at ``qpos`` (k, nq) with velocities ``qvel`` (k, nv); their
        time restarts at 0."""
        self.state[index] = 0.0
        self.state[index, self._qpos] = qpos
        self.state[index, self._qvel] = qvel

    def set_terrain(self, index: np.ndarray, heights: np.ndarray) -> None:
        """Give landers ``index`` the grounds of vertex ``heights`` (k, 11), see :mod:`.terrain`."""
        self.terrain_heights[index] = heights
        pos, quat, size = terrain.segment_boxes(heights)
        # Each box's own bounding volumes (a box's local AABB is its half sizes, centred; its
        # bounding sphere the half diagonal), not load_model's loose ones that hold any terrain:
        # the collision broadphase then skips lander-terrain pairs that cannot touch.
        bounds = size if self.tight_bounds else np.broadcast_to(LOOSE_BOUNDS, size.shape)
        rbound = np.linalg.norm(bounds, axis=-1)
        for k, i in enumerate(index):
            model_pos, model_quat, model_size, model_aabb, model_rbound = self._terrain_views[i]
            model_pos[:] = pos[k]
            model_quat[:] = quat[k]
            model_size[:] = size[k]
            model_aabb[:, 3:] = bounds[k]
            model_rbound[:] = rbound[k]

    # ------------------------------------------------------------------ stepping
    def step(self, ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance every lander one control step with actuator controls ``ctrl`` (N, nu), held
        over the ``frame_skip`` physics steps. Returns the ground contacts: legs (N, 2) bool at
        the end of the step (left, right) and hull (N,) bool, touched during any physics step."""
        self._control[:] = ctrl[:, None, :]
        self._pool.rollout(
            self.models,
            self._datas,
            self.state,
            self._control,
            control_spec=CONTROL_SPEC,
            skip_checks=True,
            nstep=self.frame_skip,
            state=self._state_out,
            sensordata=self._sensor_out,
            chunk_size=self.chunk_size,
        )
        self.previous_state, self.state = self.state, self.previous_state
        np.copyto(self.state, self._state_out[:, -1])
        touch = self._sensor_out
        # Touch sensors read normal forces, never negative: a positive sum means some contact.
        return touch[:, -1, 1:] > 0.0, np.add.reduce(touch[:, :, 0], axis=1) > 0.0

    def rollout_open_loop(
        self, controls: np.ndarray, chunk_size: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Step every lander ``T`` physics steps with ``controls`` (N, T, nu) in ONE rollout call.

        The benchmark's ceiling: the same models, data and threads as :meth:`step`, without the
        per-control-step round trip to Python. ``chunk_size``: landers per pool task (None:
        MuJoCo's default). Returns the states (N, T, nstate) and the sensor data (N, T,
        nsensordata); the landers' current state becomes the last one.
        """
        n, steps, _ = controls.shape
        states = np.empty((n, steps, self.nstate))
        sensors = np.empty((n, steps, self.model.nsensordata))
        self._pool.rollout(
            self.models,
            self._datas,
            self.state,
            np.ascontiguousarray(controls),
            control_spec=CONTROL_SPEC,
            skip_checks=True,
            nstep=steps,
            state=states,
            sensordata=sensors,
            chunk_size=chunk_size,
        )
        np.copyto(self.state, states[:, -1])
        return states, sensors

    def close(self) -> None:
        """Shut the thread pool down (idempotent)."""
        if self._pool is not None:
            self._pool.close()
            self._pool = None
