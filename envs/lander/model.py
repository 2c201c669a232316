"""lander.xml, compiled: the model's names and layout, and the loaders the physics and the
renderer share."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from . import terrain

MODEL_PATH = Path(__file__).with_name("lander.xml")
#: Actuators, in the order of lander.xml's <actuator> block.
ACTUATORS = (
    "main_engine",
    "main_engine_lateral",
    "left_engine",
    "right_engine",
    "wind",
    "turbulence",
    "attitude",
    "left_leg_motor",
    "right_leg_motor",
)
#: Joints, in qpos order.
JOINTS = ("x", "z", "angle", "left_leg", "right_leg")
#: Touch sensors, in sensordata order.
SENSORS = ("hull_touch", "left_leg_touch", "right_leg_touch")
#: Physics steps after which a falling lander's legs have settled on their stops (1 s; they
#: settle within 0.2 s).
LEG_SETTLE_STEPS = 100


LOOSE_BOUNDS = np.array(
    [terrain.MAX_SEGMENT_HALF_LENGTH, terrain.GROUND_HALF_DEPTH, terrain.SEGMENT_HALF_THICKNESS]
)
"""Half sizes of a terrain box's local AABB that hold any terrain segment (load_model's)."""


def load_model(visual: bool) -> mujoco.MjModel:
    """lander.xml compiled for stepping (``visual=False``: the visual-only geoms are discarded,
    about 20 % less work per physics step) or for rendering (everything)."""
    spec = mujoco.MjSpec.from_file(str(MODEL_PATH))
    spec.compiler.discardvisual = not visual
    model = spec.compile()
    moving = terrain_geom_ids(model)
    if visual:
        moving = np.concatenate([moving, [model.geom(f"terrain_fill_{k}").id for k in range(8)]])
    # Compiled flat, these geoms were flagged as sharing their body's orientation, which makes
    # MuJoCo ignore geom_quat; they are rotated per lander, so clear the flag.
    model.geom_sameframe[moving] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
    # Bounding volumes are compiled from the sizes; make the terrain boxes' hold any terrain, so
    # that they are valid whatever a model's terrain (LanderPhysics.set_terrain then writes each
    # box's own, and the renderer's model keeps these).
    model.geom_aabb[terrain_geom_ids(model), 3:] = LOOSE_BOUNDS
    model.geom_rbound[terrain_geom_ids(model)] = np.linalg.norm(LOOSE_BOUNDS)
    return model


def settled_legs(model: mujoco.MjModel) -> np.ndarray:
    """The leg angles (2,) of a lander in free fall: each leg pressed onto its stop by its motor
    (lander.xml), a little past the stop's angle 0 (the stop is a soft constraint). A lander
    placed with its legs exactly at 0 would have them thrown past it and spring back."""
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, LEG_SETTLE_STEPS)
    return data.qpos[[model.joint(name).qposadr[0] for name in JOINTS[3:]]].copy()


def terrain_geom_ids(model: mujoco.MjModel) -> np.ndarray:
    """Ids of the 8 terrain boxes (see :mod:`.terrain`)."""
    return np.array([model.geom(f"terrain_{k}").id for k in range(len(terrain.TERRAIN_SEGMENTS))])
