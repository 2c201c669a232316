"""The batched walker simulator shared by the TorchRL and the Gymnasium env (numpy in, numpy out).

:class:`WalkerBatch` ties :class:`~.task.WalkTask` (actions, observations, rewards, falls) to
:class:`~.physics.WalkerPhysics` (MuJoCo) and adds what neither owns: one seeded
``np.random.Generator`` per walker, the legs' current targets and the time limit. Walker ``i`` of
a batch seeded ``s`` draws everything from its own stream (``envs.seeding``: ``s``'s SeedSequence
spawned at ``i``), in the same order whatever the batch size, so it replays exactly like a
single walker seeded ``[member_seeds(s, n)[i]]``. Stepping is vectorized; only resets loop over
the walkers reset (their draws).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..seeding import Seed, generator_states, member_generators, set_generator_states
from .abstraction import decode_targets
from .physics import BODIES, WalkerPhysics, X
from .task import CONTROL_DT, WalkTask


@dataclass
class StepResult:
    """One step of N walkers: arrays with a leading batch dimension, never modified afterwards."""

    observation: np.ndarray  # (N, 19) float32, or (N,) int64 with observation="index"
    reward: np.ndarray  # (N,) float32, the sum of the components
    components: np.ndarray  # (N, C) float32, columns in task.component_names order
    terminated: np.ndarray  # (N,) bool
    truncated: np.ndarray  # (N,) bool
    state: np.ndarray  # (N,) int64, the 16-state index of the legs' targets


class WalkerBatch:
    """N walkers stepped together. See :class:`~.env.WalkerEnv` for the semantics."""

    def __init__(
        self,
        num_envs: int = 1,
        continuous: bool = False,
        observation: str = "joints",
        seed: Seed = None,
        num_threads: int | None = None,
        **options: Any,
    ) -> None:
        self.task = task = WalkTask(num_envs, continuous, observation, **options)
        self.num_envs = n = num_envs
        self.physics = physics = WalkerPhysics(n, CONTROL_DT, num_threads)
        task.bind(physics.leg_length, physics.foot_radius)
        self._arange = np.arange(n)
        self.steps = np.zeros(n, dtype=np.int64)
        #: (N, 4) the legs' targets in [-1, 1] and their 16-state index (N,).
        self.targets = np.zeros((n, 4))
        self.state = np.zeros(n, dtype=np.int64)
        self.contacts = np.zeros((n, 2), dtype=bool)
        self.observation = task.observe(
            physics.qpos, physics.qvel, self.targets, self.state, self.contacts
        )
        self._rngs: list[np.random.Generator] = []
        self.seed(seed)

    # ------------------------------------------------------------------ seeding and resets
    def seed(self, seed: Seed) -> None:
        """Give walker ``i`` the stream ``i`` of ``seed`` (envs.seeding; None: fresh entropy)."""
        self._rngs = member_generators(seed, self.num_envs)

    def generator_states(self) -> list[dict]:
        """Each walker's generator state: a checkpoint keeps them, so that a resumed run draws
        the episodes that come next instead of replaying the first ones."""
        return generator_states(self._rngs)

    def set_generator_states(self, states: list[dict]) -> None:
        set_generator_states(self._rngs, states)

    def reset(self, index: np.ndarray | None = None) -> np.ndarray:
        """Start new episodes for walkers ``index`` (all by default); the batch's observations."""
        index = self._arange if index is None else np.asarray(index, dtype=np.int64)
        if index.size == 0:
            return self.observation
        task, physics = self.task, self.physics
        k = index.size
        hips = np.empty((k, 2))
        friction = np.full(k, physics.nominal_friction)
        mass_scale = np.ones((k, len(BODIES)))
        for row, i in enumerate(index):
            hip_noise, ground, masses = task.draw_start(self._rngs[i])
            hips[row], mass_scale[row] = hip_noise, masses
            if ground is not None:
                friction[row] = ground
        physics.set_variation(index, friction, mass_scale)
        qpos, encoded = task.start_pose(hips)
        physics.set_state(index, qpos, np.zeros((k, physics.nv)), decode_targets(encoded))
        self.steps[index] = 0
        self.targets[index] = encoded
        self.state[index] = task.start_state
        # Start on the ground: the feet are placed a hair above it, so contact comes with the
        # first physics step; a standing leg is "in contact" from the start.
        self.contacts[index] = encoded[:, 0::2] < 0.0
        observation = task.observe(
            physics.qpos, physics.qvel, self.targets, self.state, self.contacts
        )
        # A new array: the previous one may still be held by the caller (e.g. as a tensor).
        self.observation = self.observation.copy()
        self.observation[index] = observation[index]
        return self.observation

    # ------------------------------------------------------------------ stepping
    def step(self, action: Any) -> StepResult:
        """Advance all walkers one control step with ``action`` (validated; ValueError if bad)."""
        task, physics = self.task, self.physics
        action = task.check_action(action)
        targets, state = task.targets(action, self.state)
        x_before = physics.qpos[:, X].copy()
        contacts = physics.step(decode_targets(targets))
        self.steps += 1
        self.targets, self.state, self.contacts = targets, state, contacts
        qpos = physics.qpos
        components, terminated = task.outcome(qpos, x_before)
        self.observation = task.observe(qpos, physics.qvel, targets, state, contacts)
        at_time_limit = self.steps >= task.max_steps
        # A row-wise reduction, not a matmul (whose rounding may depend on the batch size):
        # walker i gets bit for bit the reward it gets alone (tested).
        return StepResult(
            observation=self.observation,
            reward=np.add.reduce(components, axis=1),
            components=components,
            terminated=terminated,
            truncated=at_time_limit & ~terminated,
            state=state.copy(),
        )

    @property
    def torso_x(self) -> np.ndarray:
        """(N,) the torsos' forward positions (m), a copy."""
        return self.physics.qpos[:, X].copy()

    def close(self) -> None:
        self.physics.close()
