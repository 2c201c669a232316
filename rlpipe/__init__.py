"""rlpipe: a config-driven reinforcement-learning pipeline on TorchRL.

Importing rlpipe registers its worlds with Gymnasium (``rlpipe/<Name>-v<k>``).
"""

import os as _os

# MuJoCo picks its OpenGL backend when it is first imported; a machine without a display (CI, this
# CPU box) renders off-screen through OSMesa.
if not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "osmesa")
    _os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

__version__ = "0.1.0"

from rlpipe import envs  # noqa: E402,F401  (registers the Gymnasium ids)
