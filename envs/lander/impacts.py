"""Each lander's first ground contact within a control step, and its state just before it.

A control step is several physics steps (5 at the paper's 20 fps); a lander can touch the ground
in one of them and be off it again by the last (a bounce), and an impact slows it within the
step. The paper's tasks judge a touchdown on the lander before its impact, so the physics
records every physics step's touch sensors and state (one ``Batch.rollout`` call, as before) and
:class:`ImpactTracker` finds, per lander, the first physics step that sensed a contact and the
state that step started from.

Timing (MuJoCo's mj_step senses, then integrates): the touch sensors recorded after physics step
k read the contacts found at the state step k started from, before any of their force acted.
That state is the control step's start for k = 0, else the state recorded after step k - 1.
"""

from __future__ import annotations

import mujoco
import numpy as np

#: The state a control step records after each physics step when it tracks impacts: qpos and
#: qvel as one vector (one record item: the rollout call's Python side costs per item).
STATE = int(mujoco.mjtState.mjSTATE_QPOS | mujoco.mjtState.mjSTATE_QVEL)
#: What a control step records per physics step when it tracks impacts.
RECORDS = ("sensordata", STATE)


class ImpactTracker:
    """The last control step's first contacts of N landers (views, replaced or rewritten by
    every step: read, never keep).

    Attributes:
        touched: (N,) bool, some part touched the ground in some physics step.
        q: (N, nq + nv), for the landers touched, the state at the start of the first physics
            step that sensed a contact (the impact's position, the velocity before it); the
            state after the control step for the others.
        hull: (N,) bool, the hull is among the parts touching at that contact.
        legs: (N, 2) bool, the left / right leg is.
    """

    def __init__(self, num_envs: int, nq: int) -> None:
        self._start = np.zeros((num_envs, 2 * nq))
        self._touched = np.zeros(num_envs, dtype=bool)
        self._q = np.zeros((num_envs, 2 * nq))
        self._hull = np.zeros(num_envs, dtype=bool)
        self._legs = np.zeros((num_envs, 2), dtype=bool)
        # Most control steps touch nothing: then the attributes are these, and q the state.
        self._nothing = np.zeros(num_envs, dtype=bool)
        self._no_legs = np.zeros((num_envs, 2), dtype=bool)
        self.touched, self.hull, self.legs = self._nothing, self._nothing, self._no_legs
        self.q = self._q

    def begin(self, q: np.ndarray) -> None:
        """Remember the state (N, nq + nv) the control step starts from."""
        np.copyto(self._start, q)

    def update(self, records: dict, q: np.ndarray) -> None:
        """Find the first contacts in a control step's ``records`` (RECORDS, each (N, K, ...):
        the touch sensors hull, left leg, right leg, and the STATE); ``q`` is the state after
        the step."""
        touch = records["sensordata"]
        if not touch.any():  # nobody touched anything (touch forces are >= 0)
            self.touched, self.hull, self.legs, self.q = (
                self._nothing,
                self._nothing,
                self._no_legs,
                q,
            )
            return
        contact = np.add.reduce(touch, axis=2) > 0.0  # (N, K): any part touches
        self.touched = np.any(contact, axis=1, out=self._touched)
        self.q, self.hull, self.legs = self._q, self._hull, self._legs
        np.copyto(self._q, q)
        self._hull.fill(False)
        self._legs.fill(False)
        rows = np.flatnonzero(self._touched)
        first = contact[rows].argmax(axis=1)
        before = np.maximum(first - 1, 0)
        recorded = records[STATE][rows, before]
        self._q[rows] = np.where((first == 0)[:, None], self._start[rows], recorded)
        self._hull[rows] = touch[rows, first, 0] > 0.0
        self._legs[rows] = touch[rows, first, 1:] > 0.0
