"""rlpipe: a config-driven reinforcement-learning pipeline on TorchRL.

Importing rlpipe registers its worlds with Gymnasium (``rlpipe/<Name>-v<k>``).
"""

import os as _os

# MuJoCo picks its OpenGL backend when it is first imported; a machine without a display (CI, this
# CPU box) renders off-screen through OSMesa. (MuJoCo sets PYOPENGL_PLATFORM to match.)
if not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "osmesa")
# A MUJOCO_GL that MuJoCo does not know makes `import mujoco` itself fail, physics and all; the
# physics needs no renderer, so rlpipe imports MuJoCo with rendering off and says why where a
# video is asked for (rlpipe.run.video.renderer_problem).
_MUJOCO_GL_VALUES = {"", "enable", "enabled", "on", "true", "1", "glfw", "glx", "egl", "osmesa"}
_MUJOCO_GL_VALUES |= {"disable", "disabled", "off", "false", "0"}
if _os.environ.get("MUJOCO_GL", "").strip().lower() not in _MUJOCO_GL_VALUES:
    _os.environ["RLPIPE_REFUSED_MUJOCO_GL"] = _os.environ["MUJOCO_GL"]
    _os.environ["MUJOCO_GL"] = "disable"

# TorchRL's advisory warnings (e.g. "init_random_frames is not a multiple of frames_per_batch")
# would bury rlpipe's own one-line messages; RL_WARNINGS=True brings them back.
_os.environ.setdefault("RL_WARNINGS", "False")

__version__ = "0.1.0"

from rlpipe import envs  # noqa: E402,F401  (registers the Gymnasium ids)
