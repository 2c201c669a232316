"""rlpipe: a config-driven reinforcement-learning pipeline on TorchRL.

Importing rlpipe registers its worlds with Gymnasium (``rlpipe/<Name>-v<k>``).
"""

import os as _os

# MuJoCo picks its OpenGL backend when it is first imported; a machine without a display (CI, this
# CPU box) renders off-screen through OSMesa.
if not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "osmesa")
    _os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

# TorchRL's advisory warnings (e.g. "init_random_frames is not a multiple of frames_per_batch")
# would bury rlpipe's own one-line messages; RL_WARNINGS=True brings them back.
_os.environ.setdefault("RL_WARNINGS", "False")

__version__ = "0.1.0"

from rlpipe import envs  # noqa: E402,F401  (registers the Gymnasium ids)
