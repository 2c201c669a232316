"""Exploration: epsilon-greedy over a Q-network's greedy action (TorchRL's ``EGreedyModule``)."""

from __future__ import annotations

from torchrl.envs import EnvBase
from torchrl.modules import EGreedyModule


def egreedy(algo, env: EnvBase) -> EGreedyModule:
    """Epsilon-greedy over the actor's action; linear annealing steps with frames collected."""
    return EGreedyModule(
        env.action_spec_unbatched,
        eps_init=algo.epsilon_start,
        eps_end=algo.epsilon_end,
        annealing_num_steps=algo.epsilon_anneal_frames,
    )
