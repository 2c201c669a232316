"""Gymnasium registration of rlpipe's worlds: ``gymnasium.make("rlpipe/<Name>-v<k>")``."""

from __future__ import annotations

import gymnasium as gym

from .cartoon_walker import CartoonWalker
from .grid_world import GridWorld
from .mars_rover import MarsRover

FINITE_WORLDS = {"MarsRover": MarsRover, "GridWorld": GridWorld, "CartoonWalker": CartoonWalker}
"""Gymnasium name -> world class."""
FINITE_TIME_LIMIT = 100
"""Time limit of the registered finite worlds (the walker never terminates)."""


def make_finite_gym(
    world: str, observation: str = "index", render_mode: str | None = None, **world_kwargs
) -> gym.Env:
    """Entry point of the registered finite worlds."""
    return FINITE_WORLDS[world](**world_kwargs).gym_env(observation, render_mode)


def register_finite_worlds() -> None:
    for name in FINITE_WORLDS:
        env_id = f"rlpipe/{name}-v0"
        if env_id not in gym.registry:
            gym.register(
                env_id,
                entry_point="rlpipe.envs.registration:make_finite_gym",
                kwargs={"world": name},
                max_episode_steps=FINITE_TIME_LIMIT,
            )
