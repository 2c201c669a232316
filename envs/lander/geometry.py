"""The lander's planar rigid-body geometry, read from lander.xml: feet and body velocities.

The tasks need a few kinematic quantities that MuJoCo computes only inside a step: where the
feet are (the paper's "distance to ground", Gymnasium's "between the flags") and how fast each of
the three bodies moves (Box2D's at-rest test). :class:`LanderGeometry` computes them from the
generalized coordinates of a whole batch with a few numpy operations, without an ``MjData``.

Planar conventions (as in lander.xml): positions (x, z), angles counter-clockwise as the cameras
see them, each leg hinged to the hull and rotated by its joint angle times its axis sign.
"""

from __future__ import annotations

import mujoco
import numpy as np

#: Columns of q = (qpos, qvel): x, z, hull angle, left leg, right leg, then their velocities.
NQ = 5
X, Z, ANGLE = range(3)
VX, VZ, OMEGA = NQ + X, NQ + Z, NQ + ANGLE
LEGS, LEG_RATES = slice(3, 5), slice(NQ + 3, NQ + 5)
LEG_NAMES = ("left_leg", "right_leg")


def _planar(vector: np.ndarray) -> np.ndarray:
    return vector[[0, 2]]


class LanderGeometry:
    """Feet and centre-of-mass velocities of N landers from their q (N, 10)."""

    def __init__(self, model: mujoco.MjModel) -> None:
        hinges, corners, centres, signs = [], [], [], []
        for side in LEG_NAMES:
            geom = model.geom(side)
            if geom.type[0] != mujoco.mjtGeom.mjGEOM_BOX:
                raise ValueError(f"lander.xml's {side} must be a box (feet() reads its corners)")
            half_x, _, half_z = geom.size
            box = []
            for corner in (
                (-half_x, -half_z),
                (-half_x, half_z),
                (half_x, -half_z),
                (half_x, half_z),
            ):
                offset = np.zeros(3)
                mujoco.mju_rotVecQuat(offset, np.array([corner[0], 0.0, corner[1]]), geom.quat)
                box.append(_planar(geom.pos + offset))
            body = model.body(side)
            hinges.append(_planar(body.pos))
            corners.append(box)
            centres.append(_planar(body.ipos))
            # Counter-clockwise (camera view) is a rotation about -y.
            signs.append(-model.joint(side).axis[1])
        self._leg_hinge = np.array(hinges)[:, None, :]  # (2, 1, 2) in the hull frame
        self._corners = np.array(corners)  # (2, 4, 2) in the leg frames
        #: Centres of mass in their body frames, (3, 2): hull, left leg, right leg.
        self._centres = np.concatenate([[_planar(model.body("hull").ipos)], centres])
        self._hinges = np.concatenate([[np.zeros(2)], np.array(hinges)])  # (3, 2)
        self._leg_sign = np.array(signs)
        self._rows = np.arange(0)

    def feet(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World x of both feet (N, 2) and the height of their lowest point (N,) at ``qpos``;
        a foot is the lowest corner of its leg box."""
        leg = (qpos[:, LEGS] * self._leg_sign)[:, :, None]  # (N, 2, 1) counter-clockwise
        cos_leg, sin_leg = np.cos(leg), np.sin(leg)
        cx, cz = self._corners[..., 0], self._corners[..., 1]
        # Corners in the hull frame: hinge + R(leg) corner, (N, 2, 4).
        hx = self._leg_hinge[..., 0] + cos_leg * cx - sin_leg * cz
        hz = self._leg_hinge[..., 1] + sin_leg * cx + cos_leg * cz
        cos_a, sin_a = np.cos(qpos[:, ANGLE, None, None]), np.sin(qpos[:, ANGLE, None, None])
        world_x = qpos[:, X, None, None] + cos_a * hx - sin_a * hz
        world_z = qpos[:, Z, None, None] + sin_a * hx + cos_a * hz
        # Each leg's lowest corner, gathered by flat index (take_along_axis costs several times
        # more at small N, where every numpy call's overhead counts).
        rows = world_z.reshape(-1, 4)
        lowest = rows.argmin(axis=1)
        feet_x = world_x.reshape(-1, 4)[self._row_index(len(rows)), lowest].reshape(-1, 2)
        return feet_x, rows.min(axis=1).reshape(-1, 2).min(axis=1)

    def _row_index(self, rows: int) -> np.ndarray:
        if len(self._rows) != rows:
            self._rows = np.arange(rows)
        return self._rows

    def body_speeds(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear speed of each body's centre of mass and its angular speed, (N, 3) each, in
        the order hull, left leg, right leg (Box2D's bodies)."""
        hull_angle = q[:, ANGLE, None]
        angles = np.concatenate([hull_angle, hull_angle + q[:, LEGS] * self._leg_sign], axis=1)
        rates = np.concatenate(
            [q[:, OMEGA, None], q[:, OMEGA, None] + q[:, LEG_RATES] * self._leg_sign], axis=1
        )
        cos_b, sin_b = np.cos(angles), np.sin(angles)  # (N, 3)
        cos_a, sin_a = cos_b[:, :1], sin_b[:, :1]
        # Each centre relative to the hull's origin: R(hull) hinge + R(body) centre.
        hx, hz = self._hinges[:, 0], self._hinges[:, 1]
        cx, cz = self._centres[:, 0], self._centres[:, 1]
        hinge_x, hinge_z = cos_a * hx - sin_a * hz, sin_a * hx + cos_a * hz
        arm_x, arm_z = cos_b * cx - sin_b * cz, sin_b * cx + cos_b * cz
        # v = v_origin + omega_hull x hinge + omega_body x arm (planar: omega x r = omega (-z, x)).
        vx = q[:, VX, None] - q[:, OMEGA, None] * hinge_z - rates * arm_z
        vz = q[:, VZ, None] + q[:, OMEGA, None] * hinge_x + rates * arm_x
        return np.hypot(vx, vz), np.abs(rates)
