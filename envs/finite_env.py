"""Simulators of a FiniteMDP: a batched TorchRL env and a Gymnasium env on the same arrays."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Binary, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from .finite import FiniteMDP
from .seeding import as_seed_sequence, generator_states, set_generator_states

OBSERVATIONS = ("index", "one_hot")


def _check_observation(observation: str) -> None:
    if observation not in OBSERVATIONS:
        raise ValueError(f"observation={observation!r}; allowed: one of {', '.join(OBSERVATIONS)}")


def check_actions(
    action: np.ndarray,
    n_actions: int,
    mask: np.ndarray | None = None,
    shape: tuple[int, ...] | None = None,
) -> None:
    """Refuse actions of the wrong shape, out-of-range, non-integer or masked ones with one
    clear line."""
    if shape is not None and action.shape != shape:
        raise ValueError(
            f"action of shape {action.shape}; allowed: shape {shape} (one integer in "
            f"[0, {n_actions}) per world)"
        )
    integral = action.dtype.kind in "iu" or (
        action.dtype.kind == "f" and np.isfinite(action).all() and (action % 1 == 0).all()
    )
    if not integral:
        raise ValueError(
            f"action of dtype {action.dtype} with values {action.tolist()[:8]}; "
            f"allowed: integers in [0, {n_actions})"
        )
    if ((action < 0) | (action >= n_actions)).any():
        raise ValueError(
            f"action {action.tolist()[:8]} out of range; allowed: integers in [0, {n_actions})"
        )
    if mask is not None and not mask[np.arange(len(action)), action.astype(np.int64)].all():
        raise ValueError(
            f"action {action.tolist()[:8]} is masked in the current state; allowed: "
            "an action whose action_mask entry is True"
        )


class FiniteEnv(EnvBase):
    """A batch of N copies of a FiniteMDP as one TorchRL env (``batch_size=[N]``).

    Keys: ``"observation"`` (one-hot float32 [N, S] or index int64 [N]), ``"state"`` (index
    int64 [N], what tabular learners read), ``"action_mask"`` (bool [N, A]), ``"action"``
    (categorical int64 [N]), ``"reward"`` float32 [N, 1], ``"done"``/``"terminated"``/
    ``"truncated"``. A masked action raises ``ValueError``. The env never truncates: the time
    limit is a TorchRL ``StepCounter`` added by ``rlpipe.make`` (time limits outside the world).
    """

    def __init__(
        self,
        mdp: FiniteMDP,
        num_envs: int = 1,
        observation: str = "one_hot",
        seed: int | np.random.SeedSequence | None = None,
        device="cpu",
    ):
        if int(num_envs) < 1:
            raise ValueError(f"num_envs={num_envs}; allowed: an integer >= 1")
        _check_observation(observation)
        super().__init__(batch_size=torch.Size([num_envs]), device=device)
        self.mdp, self.encoding = mdp, observation
        n_s, n_a = mdp.n_states, mdp.n_actions
        self._cum_p = np.cumsum(mdp.P, axis=2)
        self._reward = mdp.R
        self._expected = mdp.expected_reward
        self._state = np.zeros(num_envs, dtype=np.int64)
        self._rng = np.random.default_rng(as_seed_sequence(seed))
        shape = self.batch_size
        obs = (
            Categorical(n_s, shape=shape, dtype=torch.int64)
            if observation == "index"
            else Binary(n=n_s, shape=(*shape, n_s), dtype=torch.float32)
        )
        self.observation_spec = Composite(
            observation=obs,
            state=Categorical(n_s, shape=shape, dtype=torch.int64),
            action_mask=Binary(n=n_a, shape=(*shape, n_a), dtype=torch.bool),
            shape=shape,
        )
        self.action_spec = Categorical(n_a, shape=shape, dtype=torch.int64)
        self.reward_spec = Unbounded(shape=(*shape, 1), dtype=torch.float32)
        flag = Categorical(2, shape=(*shape, 1), dtype=torch.bool)
        self.done_spec = Composite(
            done=flag, terminated=flag.clone(), truncated=flag.clone(), shape=shape
        )

    def _observe(self) -> dict[str, torch.Tensor]:
        state = torch.from_numpy(self._state.copy())
        obs = (
            state
            if self.encoding == "index"
            else torch.nn.functional.one_hot(state, self.mdp.n_states).float()
        )
        mask = torch.from_numpy(self.mdp.action_mask[self._state])
        return {"observation": obs, "state": state, "action_mask": mask}

    def _reset(self, tensordict: TensorDictBase | None, **kwargs) -> TensorDictBase:
        reset = None if tensordict is None else tensordict.get("_reset", None)
        which = (
            np.ones(self.batch_size[0], bool) if reset is None else reset.reshape(-1).cpu().numpy()
        )
        starts = self._rng.choice(self.mdp.n_states, size=int(which.sum()), p=self.mdp.start)
        self._state[which] = starts
        done = torch.zeros((*self.batch_size, 1), dtype=torch.bool)
        return TensorDict(
            {
                **self._observe(),
                "done": done,
                "terminated": done.clone(),
                "truncated": done.clone(),
            },
            batch_size=self.batch_size,
        )

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get("action").cpu().numpy()
        check_actions(
            action, self.mdp.n_actions, self.mdp.action_mask[self._state], self._state.shape
        )
        s, a = self._state, action.astype(np.int64)
        u = self._rng.random(len(s))[:, None]
        nxt = np.minimum((u > self._cum_p[s, a]).sum(axis=1), self.mdp.n_states - 1)
        terminal = self.mdp.terminal[s]
        # A terminal state pays its (expected) reward once and ends the episode where it is.
        reward = np.where(terminal, self._expected[s, a], self._reward[s, a, nxt])
        self._state = np.where(terminal, s, nxt)
        done = torch.from_numpy(terminal.copy()).unsqueeze(-1)
        return TensorDict(
            {
                **self._observe(),
                "reward": torch.from_numpy(reward.astype(np.float32))[:, None],
                "done": done,
                "terminated": done.clone(),
                "truncated": torch.zeros_like(done),
            },
            batch_size=self.batch_size,
        )

    def _set_seed(self, seed: int | np.random.SeedSequence | None) -> None:
        self._rng = np.random.default_rng(as_seed_sequence(seed))

    def generator_states(self) -> list[dict]:
        """The state of the batch's generator (one list entry): a checkpoint keeps it."""
        return generator_states([self._rng])

    def set_generator_states(self, states: list[dict]) -> None:
        set_generator_states([self._rng], states)


class FiniteGymEnv(gym.Env):
    """One FiniteMDP as a Gymnasium env; info carries ``action_mask`` and ``reward_components``."""

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, mdp: FiniteMDP, observation: str = "index", render_mode: str | None = None):
        _check_observation(observation)
        if render_mode not in (None, "ansi"):
            raise ValueError(f"render_mode={render_mode!r}; allowed: None or 'ansi'")
        self.mdp, self.encoding, self.render_mode = mdp, observation, render_mode
        n_s = mdp.n_states
        self.observation_space = (
            gym.spaces.Discrete(n_s) if observation == "index" else gym.spaces.MultiBinary(n_s)
        )
        self.action_space = gym.spaces.Discrete(mdp.n_actions)
        self._cum_p = np.cumsum(mdp.P, axis=2)
        self.state = 0

    def _obs(self):
        if self.encoding == "index":
            return int(self.state)
        return np.eye(self.mdp.n_states, dtype=np.int8)[self.state]

    def _info(self, reward: float = 0.0) -> dict:
        return {
            "action_mask": self.mdp.action_mask[self.state].copy(),
            "reward_components": {"reward": reward},
            "state": int(self.state),
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.state = int(self.np_random.choice(self.mdp.n_states, p=self.mdp.start))
        return self._obs(), self._info()

    def step(self, action):
        a = np.asarray(action)
        a = a.reshape(1) if a.size == 1 else a
        check_actions(a, self.mdp.n_actions, self.mdp.action_mask[[self.state]], (1,))
        s, a = self.state, int(a[0])
        if self.mdp.terminal[s]:
            reward = float(self.mdp.expected_reward[s, a])
            return self._obs(), reward, True, False, self._info(reward)
        nxt = int(min((self.np_random.random() > self._cum_p[s, a]).sum(), self.mdp.n_states - 1))
        reward = float(self.mdp.R[s, a, nxt])
        self.state = nxt
        return self._obs(), reward, False, False, self._info(reward)

    def render(self):
        if self.render_mode == "ansi":
            return " ".join(
                f"[{lab}]" if i == self.state else f" {lab} "
                for i, lab in enumerate(self.mdp.state_labels)
            )
        return None
