"""Off-screen frames of one walker of a batch (MuJoCo's renderer; ``MUJOCO_GL=egl`` or
``osmesa`` on machines without a display).

The renderer keeps its own copy of the model (visual geoms included: the floor's metre marks and
the walker's eye, which the stepping models discard) and one MjData: to draw walker ``i`` it
copies that walker's physics state in and renders through walker.xml's ``side`` camera, which
follows the walker's centre of mass. Nothing here touches the simulation.
"""

from __future__ import annotations

import weakref

import mujoco
import numpy as np

from .physics import STATE_SPEC, WalkerPhysics, load_model

#: Frame size (height, width): walker.xml's off-screen buffer.
FRAME = (480, 640)
CAMERA = "side"


class WalkerRenderer:
    """Draws walker ``index`` of ``physics`` at ``frame`` = (height, width)."""

    def __init__(self, physics: WalkerPhysics, frame: tuple[int, int] = FRAME) -> None:
        self.physics = physics
        self.height, self.width = frame
        self.model = load_model(visual=True)
        self.data = mujoco.MjData(self.model)
        self._renderer: mujoco.Renderer | None = None

    def render(self, index: int) -> np.ndarray:
        """An (H, W, 3) uint8 frame of walker ``index``."""
        return self.draw(self.snapshot(index))

    def snapshot(self, index: int) -> np.ndarray:
        """Walker ``index``'s physics state, copied now, for :meth:`draw` to draw later (on any
        one thread at a time)."""
        if isinstance(index, bool) or not 0 <= index < self.physics.num_envs:
            raise ValueError(
                f"index={index!r} is not allowed: expected 0..{self.physics.num_envs - 1}"
            )
        return self.physics.state[index].copy()

    def draw(self, snapshot: np.ndarray) -> np.ndarray:
        """The (H, W, 3) uint8 frame of a :meth:`snapshot`."""
        mujoco.mj_setState(self.model, self.data, snapshot, STATE_SPEC)
        mujoco.mj_forward(self.model, self.data)
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, self.height, self.width)
            # Free the GL context before interpreter shutdown tears the GL library down.
            weakref.finalize(self, self._renderer.close)
        self._renderer.update_scene(self.data, camera=CAMERA)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
