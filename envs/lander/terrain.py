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
#: Vertices forced to the pad height before smoothing (Box2D: CHUNKS // 2 - 2 ... CHUNKS // 2 + 2);
#: after smoothing the middle three (the pad, x in [-2, 2]) stay exactly at 0.
PAD_VERTICES = slice(TERRAIN_VERTICES // 2 - 2, TERRAIN_VERTICES // 2 + 3)
#: Segments (between vertex k and k + 1) that are terrain boxes; segments 4 and 5 are the pad.
TERRAIN_SEGMENTS = np.array([0, 1, 2, 3, 6, 7, 8, 9])
SEGMENT_X = (VERTEX_X[TERRAIN_SEGMENTS] + VERTEX_X[TERRAIN_SEGMENTS + 1]) / 2
SEGMENT_DX = VERTEX_X[1] - VERTEX_X[0]
#: Half thickness of a terrain box, perpendicular to its top face. At least the sine of the
#: steepest slope so that box plus fill leave no gap under the surface (a render detail only).
SEGMENT_HALF_THICKNESS = 1.0
#: Half depth (y) of ground boxes; the world is planar, the depth only matters for rendering.
GROUND_HALF_DEPTH = 0.4
#: Longest possible half segment (floor to the highest vertex over one chunk): the terrain boxes'
#: bounding volumes are set once to this size, so they stay valid (if loose) for any terrain.
MAX_SEGMENT_HALF_LENGTH = np.hypot(SEGMENT_DX, TERRAIN_MAX_HEIGHT) / 2
#: Smallest half height of a fill box (MuJoCo needs positive sizes; a vertex can touch the floor).
MIN_FILL_HALF_HEIGHT = 1e-3
#: Box2D's smoothing: each vertex is the mean of itself and its two neighbours.
SMOOTHING_KERNEL = np.full(3, 1.0 / 3.0)


def terrain_heights(rng: np.random.Generator) -> np.ndarray:
    """Box2D's recipe: vertex heights (relative to the pad top, z = 0) for one episode.

    Draws ``TERRAIN_VERTICES + 1`` heights like Gymnasium (the last one only feeds the
    wrap-around neighbour of vertex 0 in the smoothing), forces the five central ones to the pad's
    height and averages each vertex with its two neighbours (Box2D multiplies the sum by 0.33;
    1/3 keeps the pad exactly flat at z = 0).
    """
    raw = np.empty(TERRAIN_VERTICES + 2)
    raw[1:] = rng.uniform(FLOOR_Z, FLOOR_Z + TERRAIN_MAX_HEIGHT, size=TERRAIN_VERTICES + 1)
    raw[0] = raw[-1]  # Python's height[-1]: the left neighbour of vertex 0
    raw[1:][PAD_VERTICES] = 0.0
    return np.convolve(raw, SMOOTHING_KERNEL, mode="valid")


def flat_heights() -> np.ndarray:
    """A flat ground at the pad's height (the paper's tasks)."""
    return np.zeros(TERRAIN_VERTICES)


def segment_boxes(heights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Box geometry of the terrain segments for vertex ``heights`` (..., 11).

    Returns ``(pos, quat, size)`` for the segments of :data:`TERRAIN_SEGMENTS`: box centres
    (..., 8, 3), orientations as MuJoCo quaternions (..., 8, 4) (rotations about the y axis, so
    that each box's top face is its segment) and half sizes (..., 8, 3).
    """
    z1 = heights[..., TERRAIN_SEGMENTS]
    dz = heights[..., TERRAIN_SEGMENTS + 1] - z1
    length = np.sqrt(SEGMENT_DX**2 + dz * dz)
    cos_slope, sin_slope = SEGMENT_DX / length, dz / length
    shape = (*dz.shape, 3)
    # The centre sits one half thickness below the segment's midpoint, along its normal.
    pos = np.zeros(shape)
    pos[..., 0] = SEGMENT_X + SEGMENT_HALF_THICKNESS * sin_slope
    pos[..., 2] = z1 + dz / 2 - SEGMENT_HALF_THICKNESS * cos_slope
    # A rotation by -slope about +y (half-angle formulas) maps the box's x axis onto the segment.
    quat = np.zeros((*dz.shape, 4))
    quat[..., 0] = np.sqrt((1.0 + cos_slope) / 2)
    quat[..., 2] = -sin_slope / (2 * quat[..., 0])
    size = np.empty(shape)
    size[..., 0] = length / 2
    size[..., 1] = GROUND_HALF_DEPTH
    size[..., 2] = SEGMENT_HALF_THICKNESS
    return pos, quat, size


def fill_boxes(heights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Visual boxes filling the ground under each terrain segment: centre z and half height
    (..., 8), from the floor up to the lower end of the segment."""
    top = np.minimum(heights[..., TERRAIN_SEGMENTS], heights[..., TERRAIN_SEGMENTS + 1])
    return (top + FLOOR_Z) / 2, np.maximum((top - FLOOR_Z) / 2, MIN_FILL_HALF_HEIGHT)


def ground_height(heights: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Height of the ground surface at ``x`` (linear between vertices, flat beyond the ends)."""
    return np.interp(x, VERTEX_X, heights)
