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


class Epsilon:
    """What a checkpoint keeps of an EGreedyModule: its current rate only (its start, end and
    annealing come from the config, so a resume may change them)."""

    def __init__(self, explore: EGreedyModule):
        self.explore = explore

    def state_dict(self) -> dict[str, float]:
        return {"eps": float(self.explore.eps)}

    def load_state_dict(self, saved: dict[str, float]) -> None:
        self.explore.eps.fill_(float(saved["eps"]))
