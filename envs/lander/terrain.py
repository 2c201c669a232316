"""The lander's ground: Gymnasium's LunarLander-v3 terrain recipe, as MuJoCo boxes.

Box2D's moon is a polyline over 11 vertices 2 units apart (x = -10 ... 10 here, the pad centred
at 0): random heights, the five central ones forced to the pad's height, then smoothed by a
3-point average. The pad segments (x in [-2, 2]) are the fixed ``pad`` box of lander.xml; each of
the other 8 segments is a box whose top face is exactly the segment (``terrain_<k>``) plus a
visual-only box filling the ground below it (``terrain_fill_<k>``).

Everything here is plain numpy: :func:`terrain_heights` draws the vertex heights from a seeded
generator, :func:`segment_boxes` turns them into box positions, orientations and sizes that
:class:`~.physics.LanderPhysics` writes into one lander's MjModel.
"""

from __future__ import annotations

import numpy as np

#: Number of polyline vertices (Box2D's CHUNKS).
TERRAIN_VERTICES = 11
#: Horizontal extent of the scene (Box2D: VIEWPORT_W / SCALE = 600 / 30).
SCENE_WIDTH = 20.0
#: Height of Gymnasium's viewport (VIEWPORT_H / SCALE = 400 / 30).
SCENE_HEIGHT = 400.0 / 30.0
#: The pad is Box2D's helipad_y = H / 4 above the floor; here it is the origin of z.
FLOOR_Z = -SCENE_HEIGHT / 4
#: Box2D draws vertex heights uniformly in [0, H / 2] above the floor.
TERRAIN_MAX_HEIGHT = SCENE_HEIGHT / 2
#: Vertex x coordinates: -10, -8, ..., 10.
VERTEX_X = np.linspace(-SCENE_WIDTH / 2, SCENE_WIDTH / 2, TERRAIN_VERTICES)
#: Vertices forced to the pad height before smoothing (Box2D: CHUNKS // 2 - 2 ... CHUNKS // 2 + 2).
PAD_VERTICES = slice(TERRAIN_VERTICES // 2 - 2, TERRAIN_VERTICES // 2 + 3)
#: Segments (between vertex k and k + 1) that are terrain boxes; segments 4 and 5 are the pad.
TERRAIN_SEGMENTS = (0, 1, 2, 3, 6, 7, 8, 9)
#: Half thickness of a terrain box, perpendicular to its top face. At least the sine of the
#: steepest slope so that box plus fill leave no gap under the surface (a render detail only).
SEGMENT_HALF_THICKNESS = 1.0
#: Half depth (y) of ground boxes; the world is planar, the depth only matters for rendering.
GROUND_HALF_DEPTH = 0.4
#: Smallest half height of a fill box (MuJoCo needs positive sizes; a vertex can touch the floor).
MIN_FILL_HALF_HEIGHT = 1e-3


def terrain_heights(rng: np.random.Generator) -> np.ndarray:
    """Box2D's recipe: vertex heights (relative to the pad top, z = 0) for one episode.

    Draws ``TERRAIN_VERTICES + 1`` heights like Gymnasium (the last one only feeds the
    wrap-around neighbour of vertex 0 in the smoothing), forces the pad vertices and averages each
    vertex with its two neighbours (Box2D multiplies the sum by 0.33; 1/3 keeps the pad exactly
    flat at z = 0).
    """
    raw = rng.uniform(0.0, TERRAIN_MAX_HEIGHT, size=TERRAIN_VERTICES + 1) + FLOOR_Z
    raw[PAD_VERTICES] = 0.0
    index = np.arange(TERRAIN_VERTICES)
    smooth = (raw[index - 1] + raw[index] + raw[index + 1]) / 3.0
    smooth[PAD_VERTICES] = 0.0
    return smooth


def flat_heights() -> np.ndarray:
    """A flat ground at the pad's height (the paper's tasks)."""
    return np.zeros(TERRAIN_VERTICES)


def segment_boxes(heights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Box geometry of the terrain segments for vertex ``heights``.

    Returns ``(pos, quat, size, fill)`` for the segments of :data:`TERRAIN_SEGMENTS`: box centres
    (8, 3), orientations as MuJoCo quaternions (8, 4) (a rotation about the y axis), half sizes
    (8, 3), and the visual fill boxes as (8, 2) ``(centre z, half height)`` under each segment.
    """
    seg = np.asarray(TERRAIN_SEGMENTS)
    x1, x2 = VERTEX_X[seg], VERTEX_X[seg + 1]
    z1, z2 = heights[seg], heights[seg + 1]
    dx, dz = x2 - x1, z2 - z1
    length = np.hypot(dx, dz)
    slope = np.arctan2(dz, dx)
    # Unit normal of the top face (pointing up); the centre sits one half thickness below it.
    normal_x, normal_z = -dz / length, dx / length
    pos = np.zeros((seg.size, 3))
    pos[:, 0] = (x1 + x2) / 2 - SEGMENT_HALF_THICKNESS * normal_x
    pos[:, 2] = (z1 + z2) / 2 - SEGMENT_HALF_THICKNESS * normal_z
    # A rotation by -slope about +y maps the box's x axis onto (cos slope, 0, sin slope).
    quat = np.zeros((seg.size, 4))
    quat[:, 0] = np.cos(-slope / 2)
    quat[:, 2] = np.sin(-slope / 2)
    size = np.empty((seg.size, 3))
    size[:, 0] = length / 2
    size[:, 1] = GROUND_HALF_DEPTH
    size[:, 2] = SEGMENT_HALF_THICKNESS
    fill_top = np.minimum(z1, z2)
    fill = np.stack([(fill_top + FLOOR_Z) / 2, (fill_top - FLOOR_Z) / 2], axis=1)
    return pos, quat, size, fill


def ground_height(heights: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Height of the ground surface at ``x`` (linear between vertices, flat beyond the ends)."""
    return np.interp(x, VERTEX_X, heights)
