"""The walker as a batched TorchRL env, :class:`WalkerEnv` (the Gymnasium env is in gym_env.py).

Both wrap the same :class:`~.core.WalkerBatch` (MuJoCo physics + task), so a policy, a seed and an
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
from .abstraction import NUM_STATES
from .core import WalkerBatch
from .render import WalkerRenderer
from .task import CONTROL_DT


class WalkerEnv(EnvBase):
    """N MuJoCo Cartoon Walkers stepped in one call into MuJoCo's C code (TorchRL ``EnvBase``).

    ## Description
    The lecture's Cartoon Walker (16 states, 4 actions) rebuilt as physics (walker.xml: a
    planar torso on x, z and pitch joints, two legs with a hip hinge, a lift slide and an
    ankle held parallel to the torso, position servos, flat feet with friction on a floor).
    ``batch_size=[num_envs]``: one :meth:`step` advances all walkers in one
    ``mujoco.batch.Batch`` call (50 physics steps of 0.01 s per 0.5 s action), and finished
    walkers are reset alone (the ``"_reset"`` mask). The task is :class:`~.task.WalkTask`.

    ## Action Space
    ``"action"``: int64 [N], Categorical(4): the lecture's toggles, 0 right leg up/down, 1 right
    back/forward, 2 left up/down, 3 left back/forward. With ``continuous=True`` float32 [N, 4] in
    [-1, 1]: the four joint targets (right lift, right hip, left lift, left hip). An action out
    of range, of the wrong shape or dtype, or NaN raises ``ValueError``.

    ## Observation Space
    ``"observation"``: float32 [N, 19] with ``observation="joints"`` (torso height and pitch,
    velocities, joint positions, rates and targets, feet contacts; ``env.observation_names``),
    or int64 [N], Categorical(16), the 16-state index of the legs' targets with
    ``observation="index"``. ``"state"``: int64 [N], that index, in both (tabular learners
    read it).

    ## Rewards
    ``"reward"`` float32 [N, 1], the sum of the components ``progress`` (56 per metre the torso
    moved forward: a nominal stroke earns the Cartoon Walker's 10) and ``fall`` (-10). With
    ``reward_components=True`` each step also carries them, as the float32 [N, 1] entries of the
    nested ``"reward_components"``.

    ## Starting State
    The legs in ``start_state`` (0: both back and down), with the start pose, the ground's
    friction and the bodies' masses drawn per walker from its own generator: walker ``i`` of an
    env seeded ``s`` draws from stream ``i`` of ``s`` (``rlpipe.envs.seeding``), so it replays
    exactly as a single env seeded ``[member_seeds(s, num_envs)[i]]``, and envs seeded
    differently share no walker's stream. :meth:`generator_states` and
    :meth:`set_generator_states` save and restore the streams (a checkpoint keeps them).

    ## Episode End
    ``"terminated"`` on a fall (torso 0.07 m below standing height or pitched beyond 0.5 rad),
    ``"truncated"`` at ``max_steps`` (100 actions = 50 s; outside the physics), ``"done"``;
    bool [N, 1].

    ## Arguments
    ``num_envs`` (1), ``continuous`` (False), ``observation`` ("joints" or "index"), ``seed``
    (an int, a numpy ``SeedSequence``, a list of one per walker, or None: fresh entropy),
    ``device`` ("cpu"; data are produced on the CPU and moved), ``num_threads`` (threads that
    step the walkers, the caller included; None: one per core from 32 walkers up, else 1),
    ``reward_components`` (False), and the task's options ``max_steps``, ``start_state`` and
    ``vary_physics`` (True). Bad values raise a one-line ``ValueError``.
    """

    def __init__(
        self,
        num_envs: int = 1,
        continuous: bool = False,
        observation: str = "joints",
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
        self.batch = WalkerBatch(
            num_envs, continuous, observation, seed, num_threads, **task_options
        )
        self.with_components = reward_components
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        task = self.batch.task
        self.continuous = continuous
        self.observation_mode = observation
        self.observation_names = task.observation_names
        self.component_names = task.component_names
        self._renderer: WalkerRenderer | None = None
        n, device = num_envs, self.device
        flag = Categorical(2, shape=(n, 1), dtype=torch.bool, device=device)
        scalar = Unbounded(shape=(n, 1), dtype=torch.float32, device=device)
        index = Categorical(NUM_STATES, shape=(n,), dtype=torch.int64, device=device)
        if observation == "index":
            obs = index.clone()
        else:
            obs = Unbounded(shape=(n, task.observation_dim), dtype=torch.float32, device=device)
        observations = {"observation": obs, "state": index}
        if reward_components:
            observations["reward_components"] = Composite(
                {name: scalar.clone() for name in task.component_names}, shape=(n,)
            )
        self.observation_spec = Composite(observations, shape=(n,))
        if continuous:
            self.action_spec = Bounded(-1.0, 1.0, shape=(n, 4), dtype=torch.float32, device=device)
        else:
            self.action_spec = Categorical(
                task.num_actions, shape=(n,), dtype=torch.int64, device=device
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
        """Each walker's generator state (see ## Starting State)."""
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
        false = self._false
        entries = {
            "observation": torch.from_numpy(observation),
            "state": torch.from_numpy(self.batch.state.copy()),
            "done": false.clone(),
            "terminated": false.clone(),
            "truncated": false.clone(),
        }
        if self.with_components:
            n = self.batch.num_envs
            zeros = torch.zeros((n, len(self.component_names)), dtype=torch.float32)
            entries["reward_components"] = self._components(zeros)
        return self._tensordict(entries)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get("action").detach()
        result = self.batch.step(action.numpy() if self._on_cpu else action.cpu().numpy())
        column, tensor = self._column, torch.from_numpy
        entries = {
            "observation": tensor(result.observation),
            "state": tensor(result.state),
            "reward": tensor(result.reward.reshape(column)),
            "done": tensor((result.terminated | result.truncated).reshape(column)),
            "terminated": tensor(result.terminated.reshape(column)),
            "truncated": tensor(result.truncated.reshape(column)),
        }
        if self.with_components:
            entries["reward_components"] = self._components(torch.from_numpy(result.components))
        return self._tensordict(entries)

    @classmethod
    def _complete_done(cls, done_spec: Composite, data: TensorDictBase) -> TensorDictBase:
        # As LanderEnv: _step and _reset always return done, terminated and truncated in their
        # spec's shape (check_env_specs tests it), so TorchRL's completion pass has nothing to do.
        return data

    def _components(self, components: torch.Tensor) -> TensorDict:
        """The (N, C) component columns as a nested TensorDict of (N, 1) entries."""
        columns = components.split(1, dim=1)
        return TensorDict._new_unsafe(
            dict(zip(self.component_names, columns)), batch_size=self.batch_size, device=self._cpu
        )

    def _tensordict(self, entries: dict[str, Any]) -> TensorDict:
        # TensorDict._new_unsafe skips validation (as LanderEnv): every entry here is built with
        # the right shape. Tensors share the numpy buffers, which the simulator never writes
        # again.
        out = TensorDict._new_unsafe(entries, batch_size=self.batch_size, device=self._cpu)
        return out if self._on_cpu else out.to(self.device)

    @property
    def torso_x(self) -> np.ndarray:
        """(N,) the torsos' forward positions in metres (numpy)."""
        return self.batch.torso_x

    # ------------------------------------------------------------------ extras
    @property
    def render_fps(self) -> int:
        """Frames per second of a video of :meth:`render` frames, one per action: real time."""
        return round(1.0 / CONTROL_DT)

    def render(self, index: int = 0) -> np.ndarray:
        """(H, W, 3) uint8 side view of walker ``index``, the camera following its torso."""
        return self.draw(self.snapshot(index))

    def snapshot(self, index: int = 0):
        """What :meth:`render` would draw of walker ``index`` now, copied, for :meth:`draw` to
        draw later (the evaluation draws its videos on a worker thread)."""
        return self._renderer_of_batch().snapshot(index)

    def draw(self, snapshot) -> np.ndarray:
        """The (H, W, 3) uint8 frame of a :meth:`snapshot` (one thread at a time)."""
        return self._renderer_of_batch().draw(snapshot)

    def _renderer_of_batch(self) -> WalkerRenderer:
        if self._renderer is None:
            self._renderer = WalkerRenderer(self.batch.physics)
        return self._renderer

    def close(self, *, raise_if_closed: bool = True) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.batch.close()
        super().close(raise_if_closed=raise_if_closed)
