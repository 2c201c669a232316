"""The lander as a batched TorchRL env, :class:`LanderEnv` (the Gymnasium env is in gym_env.py).

Both wrap the same :class:`~.core.LanderBatch` (MuJoCo physics + task), so a policy, a seed and an
episode mean the same thing in both.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from ..seeding import Seed
from .core import LanderBatch
from .render import LanderRenderer, make_renderer


class LanderEnv(EnvBase):
    """N MuJoCo lunar landers stepped in one call into MuJoCo's C code (TorchRL ``EnvBase``).

    ## Description
    Gymnasium's LunarLander-v3 rebuilt in MuJoCo (lander.xml: hull, legs held by Box2D's
    torque-limited motors, touch sensors, thrusters as site actuators, a flat pad between two
    flags and seeded uneven terrain),
    plus the student paper's two tasks. ``batch_size=[num_envs]``: one :meth:`step` advances all
    landers in one ``mujoco.batch.Batch`` call on a persistent thread pool (one MjData per
    thread, each lander's state a row, warm start included; ``nstep`` = frame skip: 2 physics
    steps of 0.01 s per 50 Hz control step, 5 per 20 Hz step),
    and finished landers are reset alone (the ``"_reset"`` mask). Tasks: ``"land"`` (default,
    :class:`~.land.LandTask`), ``"direct_landing"`` and ``"stable_control"``
    (:class:`~.direct_landing.DirectLandingTask`, :class:`~.stable_control.StableControlTask`,
    scene mapping in :mod:`.paper`); see those classes for each task's details.

    ## Action Space
    ``"action"``: int64 [N], Categorical over 4 actions (land: nothing, left, main, right) or 6
    (paper: neutral, accelerate, left, right, left+accelerate, right+accelerate); with
    ``continuous=True`` float32 [N, 2] in [-1, 1] (Gymnasium's throttle semantics). An action out
    of range, of the wrong shape or dtype, or NaN raises ``ValueError``.

    ## Observation Space
    ``"observation"``: float32 [N, 8] for land (Gymnasium's normalized x, y, vx, vy, angle,
    angular velocity, leg contacts) or [N, 11] for the paper's tasks (its inputs: velocities,
    accelerations, angular velocity, heading, position and distances to the far edges).
    ``env.observation_names`` names the entries.

    ## Rewards
    ``"reward"`` float32 [N, 1], the (float32, row-wise) sum of the reward's components (land:
    shaping, main_engine, side_engine, crash, out_of_scene, rest; paper: the terms of its reward
    functions, optionally as deltas). With ``reward_components=True`` each step also carries
    them, as the float32 [N, 1] entries of the nested ``"reward_components"``.

    ## Starting State
    Drawn per lander from its own generator: lander ``i`` of an env seeded ``s`` draws from
    stream ``i`` of ``s`` (``rlpipe.envs.seeding``: ``s``'s SeedSequence spawned at ``i``), so it
    replays exactly as a single env seeded ``[member_seeds(s, num_envs)[i]]``, and envs seeded
    differently share no lander's stream. :meth:`generator_states` and
    :meth:`set_generator_states` save and restore the streams (a checkpoint keeps them).

    ## Episode End
    ``"terminated"`` (crash, leaving the scene, at rest / touchdown, out of fuel), ``"truncated"``
    (``max_steps``, outside the physics; the paper's tasks' ``truncated_ends`` can report other
    ends as truncations, or none) and ``"done"``, bool [N, 1]. ``"success"`` bool [N, 1] is
    True on the step that ends a successful episode (land: at rest between the flags; direct
    landing: the paper's soft touchdown; stable control: upright and slow at the time limit).
    :attr:`fuel_used` (numpy, [N]): seconds of full main-engine burn so far in each episode.

    ## Arguments
    ``num_envs`` (1), ``task`` ("land"), ``continuous`` (False), ``seed`` (an int, a numpy
    ``SeedSequence``, a list of one per lander, or None: fresh entropy),
    ``device`` ("cpu"; data are produced on the CPU and moved), ``num_threads`` (threads that
    step the landers, the caller included; None: one per core from 32 landers up, else 1),
    ``reward_components`` (False; True adds the nested ``"reward_components"`` to the specs and
    the data: 4 to 7 more tensors for TorchRL to move each step: about a third of the steps per
    second at N = 1, see bench/results.md; the Gymnasium env always has them in ``info``), and
    the task's options: ``max_steps``,
    ``gravity``, ``enable_wind``, ``wind_power``, ``turbulence_power``, ``fuel_capacity`` and, for
    the paper's tasks, ``delta_reward``, rlpipe's ``outcome_reward``, ``time_penalty`` and
    ``landing_shaping``, and the paper's readings (``start_x``, ``start_y``, ``start_speed``,
    ``start_tilt``, ``start_spin``, ``heading_test``, ``speed_test``, ``truncated_ends``,
    ``log_floor``, ``distance``, ``speed_unit``: docs/paper_readings.md). Bad values raise a
    one-line ``ValueError``.
    """

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "land",
        continuous: bool = False,
        seed: Seed = None,
        device: Any = "cpu",
        num_threads: int | None = None,
        reward_components: bool = False,
        **task_options: Any,
    ) -> None:
        if not isinstance(reward_components, bool):
            raise ValueError(
                f"reward_components={reward_components!r} is not allowed: expected True or False"
            )
        self.batch = LanderBatch(num_envs, task, continuous, seed, num_threads, **task_options)
        self.with_components = reward_components
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        self.task_name = task
        self.continuous = continuous
        spec_task = self.batch.task
        self.observation_names = spec_task.observation_names
        self.component_names = spec_task.component_names
        self._renderer: LanderRenderer | None = None
        n = num_envs
        flag = Categorical(2, shape=(n, 1), dtype=torch.bool, device=self.device)
        scalar = Unbounded(shape=(n, 1), dtype=torch.float32, device=self.device)
        observations = {
            "observation": Unbounded(
                shape=(n, spec_task.observation_dim), dtype=torch.float32, device=self.device
            ),
            "success": flag.clone(),
        }
        if reward_components:
            observations["reward_components"] = Composite(
                {name: scalar.clone() for name in spec_task.component_names}, shape=(n,)
            )
        self.observation_spec = Composite(observations, shape=(n,))
        if continuous:
            self.action_spec = Bounded(
                -1.0, 1.0, shape=(n, 2), dtype=torch.float32, device=self.device
            )
        else:
            self.action_spec = Categorical(
                spec_task.num_actions, shape=(n,), dtype=torch.int64, device=self.device
            )
        self.reward_spec = scalar.clone()
        self.done_spec = Composite(
            done=flag.clone(), terminated=flag.clone(), truncated=flag.clone(), shape=(n,)
        )
        self._cpu = torch.device("cpu")
        self._on_cpu = self.device == self._cpu
        self._false = torch.zeros((n, 1), dtype=torch.bool)
        self._column = (n, 1)

    # ------------------------------------------------------------------ EnvBase
    def _set_seed(self, seed: Seed) -> None:
        self.batch.seed(seed)

    def generator_states(self) -> list[dict]:
        """Each lander's generator state (see ## Starting State)."""
        return self.batch.generator_states()

    def set_generator_states(self, states: list[dict]) -> None:
        self.batch.set_generator_states(states)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        index = None
        if tensordict is not None:
            mask = tensordict.get("_reset", None)
            if mask is not None:
                index = mask.reshape(-1).nonzero().reshape(-1).cpu().numpy()
        observation = self.batch.reset(index)
        n = self.batch.num_envs
        false = self._false
        entries = {
            "observation": torch.from_numpy(observation),
            "done": false.clone(),
            "terminated": false.clone(),
            "truncated": false.clone(),
            "success": false.clone(),
        }
        if self.with_components:
            zeros = torch.zeros((n, len(self.component_names)), dtype=torch.float32)
            entries["reward_components"] = self._components(zeros)
        return self._tensordict(entries)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get("action").detach()
        result = self.batch.step(action.numpy() if self._on_cpu else action.cpu().numpy())
        # Per-step cost matters at small N: the flags are combined and shaped in numpy, whose
        # operations cost a fraction of torch's on tiny arrays (bench/results.md, lander_env).
        column, tensor = self._column, torch.from_numpy
        entries = {
            "observation": tensor(result.observation),
            "reward": tensor(result.reward.reshape(column)),
            "done": tensor((result.terminated | result.truncated).reshape(column)),
            "terminated": tensor(result.terminated.reshape(column)),
            "truncated": tensor(result.truncated.reshape(column)),
            "success": tensor(result.success.reshape(column)),
        }
        if self.with_components:
            entries["reward_components"] = self._components(torch.from_numpy(result.components))
        return self._tensordict(entries)

    @classmethod
    def _complete_done(cls, done_spec: Composite, data: TensorDictBase) -> TensorDictBase:
        # TorchRL's EnvBase runs this after every step and reset to add missing done entries and
        # reshape misshapen ones. _step and _reset always return done, terminated and truncated
        # in their spec's shape (check_env_specs tests it), so here the pass, about a tenth of a
        # step at N = 1, has nothing to do (bench/results.md, lander_env).
        return data

    def _components(self, components: torch.Tensor) -> TensorDict:
        """The (N, C) component columns as a nested TensorDict of (N, 1) entries."""
        columns = components.split(1, dim=1)
        return TensorDict._new_unsafe(
            dict(zip(self.component_names, columns)), batch_size=self.batch_size, device=self._cpu
        )

    def _tensordict(self, entries: dict[str, Any]) -> TensorDict:
        # TensorDict._new_unsafe skips validation (TorchRL's own wrappers do the same): every
        # entry here is built with the right shape. Tensors share the numpy buffers, which the
        # simulator never writes again.
        out = TensorDict._new_unsafe(entries, batch_size=self.batch_size, device=self._cpu)
        return out if self._on_cpu else out.to(self.device)

    @property
    def fuel_used(self) -> np.ndarray:
        """Seconds of full main-engine burn so far in each lander's episode (N,)."""
        return self.batch.fuel_used.copy()

    # ------------------------------------------------------------------ extras
    @property
    def render_fps(self) -> int:
        """Frames per second of a video of :meth:`render` frames: the task's control rate."""
        return round(1.0 / self.batch.task.control_dt)

    def render(self, index: int = 0) -> np.ndarray:
        """(H, W, 3) uint8 frame of lander ``index``: the whole scene, pad and flags included."""
        return self.draw(self.snapshot(index))

    def snapshot(self, index: int = 0):
        """What :meth:`render` would draw of lander ``index`` now, copied, for :meth:`draw` to
        draw later (the evaluation draws its videos on a worker thread)."""
        return self._renderer_of_batch().snapshot(index, self.batch.last_commands)

    def draw(self, snapshot) -> np.ndarray:
        """The (H, W, 3) uint8 frame of a :meth:`snapshot` (one thread at a time)."""
        return self._renderer_of_batch().draw(snapshot)

    def _renderer_of_batch(self) -> LanderRenderer:
        if self._renderer is None:
            self._renderer = make_renderer(self.batch)
        return self._renderer

    def close(self, *, raise_if_closed: bool = True) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.batch.close()
        super().close(raise_if_closed=raise_if_closed)
