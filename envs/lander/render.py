"""Off-screen frames of one lander of a batch (MuJoCo's renderer; ``MUJOCO_GL=osmesa`` on CPUs).

The renderer keeps its own copy of the model and one MjData: to draw lander ``i`` it copies that
lander's terrain geoms and physics state in, lights the flames of the engines that fired on the
last step, and renders through a fixed orthographic camera that frames the whole scene (pad and
flags included). Nothing here touches the simulation.
"""

from __future__ import annotations

import weakref

import mujoco
import numpy as np

from . import terrain
from .core import LanderBatch
from .physics import STATE_SPEC, LanderPhysics, load_model, terrain_geom_ids
from .task_base import LEFT, MAIN, RATE, RIGHT

#: Flame opacity at full throttle (the flames are invisible when the engine is off).
FLAME_ALPHA = 0.9
#: Frame sizes (height, width): Gymnasium's 600 x 400 viewport, the paper's square scene.
LAND_FRAME = (400, 600)
PAPER_FRAME = (500, 500)


class LanderRenderer:
    """Draws lander ``index`` of ``physics`` through ``camera`` at ``frame`` = (height, width)."""

    def __init__(self, physics: LanderPhysics, camera: str, frame: tuple[int, int]) -> None:
        self.physics = physics
        self.camera = camera
        self.height, self.width = frame
        # The physics models dropped the visual-only geoms: draw with the full model.
        self.model = load_model(visual=True)
        self.data = mujoco.MjData(self.model)
        self._boxes = terrain_geom_ids(self.model)
        self._fills = np.array([self.model.geom(f"terrain_fill_{k}").id for k in range(8)])
        self._flames = [
            self.model.geom(name).id for name in ("main_flame", "left_flame", "right_flame")
        ]
        self._renderer: mujoco.Renderer | None = None

    def render(self, index: int, commands: np.ndarray) -> np.ndarray:
        """An (H, W, 3) uint8 frame of lander ``index``."""
        return self.draw(self.snapshot(index, commands))

    def snapshot(self, index: int, commands: np.ndarray) -> tuple[np.ndarray, ...]:
        """What a frame of lander ``index`` shows, copied now (its terrain, engine commands and
        physics state), for :meth:`draw` to draw later, on any one thread at a time."""
        if not 0 <= index < self.physics.num_envs:
            raise ValueError(
                f"index={index} is not allowed: expected 0..{self.physics.num_envs - 1}"
            )
        physics = self.physics
        return (
            physics.terrain_heights[index].copy(),
            np.array(commands[index], dtype=float),
            physics.state[index].copy(),
        )

    def draw(self, snapshot: tuple[np.ndarray, ...]) -> np.ndarray:
        """The (H, W, 3) uint8 frame of a :meth:`snapshot`."""
        self._put(*snapshot)
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, self.height, self.width)
            # Free the GL context before interpreter shutdown tears OSMesa down.
            weakref.finalize(self, self._renderer.close)
        self._renderer.update_scene(self.data, camera=self.camera)
        return self._renderer.render()

    def update(self, index: int, commands: np.ndarray) -> None:
        """Put lander ``index`` (its terrain, state and flames) into :attr:`model` and
        :attr:`data`, as :meth:`render` draws it (MuJoCo's viewer can show them too)."""
        self._put(*self.snapshot(index, commands))

    def _put(self, heights: np.ndarray, command: np.ndarray, state: np.ndarray) -> None:
        model = self.model
        pos, quat, size = terrain.segment_boxes(heights)
        boxes, fills = self._boxes, self._fills
        model.geom_pos[boxes], model.geom_quat[boxes], model.geom_size[boxes] = pos, quat, size
        model.geom_pos[fills, 2], model.geom_size[fills, 2] = terrain.fill_boxes(heights)
        # The paper's turns show as the side engine that would turn the lander that way.
        throttle = (
            command[MAIN],
            max(command[LEFT], float(command[RATE] > 0)),
            max(command[RIGHT], float(command[RATE] < 0)),
        )
        for geom, power in zip(self._flames, throttle):
            model.geom_rgba[geom, 3] = FLAME_ALPHA * min(float(power), 1.0)
        mujoco.mj_setState(model, self.data, state, STATE_SPEC)
        mujoco.mj_forward(model, self.data)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def make_renderer(batch: LanderBatch) -> LanderRenderer:
    """The renderer for ``batch``'s task: Gymnasium's viewport for land, the paper's scene else."""
    if batch.task.name == "land":
        return LanderRenderer(batch.physics, "scene", LAND_FRAME)
    return LanderRenderer(batch.physics, "paper_scene", PAPER_FRAME)
