"""Videos of evaluation episodes, and whether this machine can render them at all.

Videos are an optional extra: where MuJoCo's renderer cannot start (no OSMesa, no EGL, a wrong
``MUJOCO_GL``, a broken GL driver), a run skips its videos with one warning line naming the cause
and the fix, and everything else (evaluation, summary.json, checkpoints, W&B, the exit code) is
what it would be without videos. ``renderer_problem`` finds out once per process, by rendering
one frame in a child process: a broken driver may take down the process that tries it.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

REFUSED_MUJOCO_GL = "RLPIPE_REFUSED_MUJOCO_GL"
"""Set by ``import rlpipe`` to a MUJOCO_GL value MuJoCo does not know (MuJoCo would refuse to
import at all; rlpipe imports it with rendering disabled instead)."""
PROBE_TIMEOUT_S = 120.0
PROBE = """
import mujoco
model = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size="1"/></worldbody></mujoco>')
renderer = mujoco.Renderer(model, 16, 16)
renderer.update_scene(mujoco.MjData(model))
assert renderer.render().shape == (16, 16, 3)
renderer.close()
"""
FIXES = {
    "osmesa": "install Debian's libosmesa6 (`make system`, or apt-get install libosmesa6), or "
    "set MUJOCO_GL=egl where EGL works",
    "egl": "install an EGL driver (Debian: libegl1 libgl1-mesa-dri), or set MUJOCO_GL=osmesa "
    "with libosmesa6",
}
OTHER_FIX = (
    "on a machine without a display set MUJOCO_GL=osmesa (with Debian's libosmesa6) or "
    "MUJOCO_GL=egl"
)
_warned: set[str] = set()


@functools.cache
def renderer_problem() -> str | None:
    """None if MuJoCo renders off-screen here; else one line: the cause and the fix."""
    refused = os.environ.get(REFUSED_MUJOCO_GL)
    if refused is not None:
        return (
            f"MUJOCO_GL={refused!r} is not a renderer MuJoCo knows; fix: MUJOCO_GL=osmesa "
            "(with Debian's libosmesa6) or MUJOCO_GL=egl"
        )
    backend = os.environ.get("MUJOCO_GL", "").strip().lower()
    fix = FIXES.get(backend, OTHER_FIX)
    shown = f"MUJOCO_GL={backend or '(unset)'}"
    mismatch = _backend_chosen_before(backend)
    if mismatch:
        return mismatch
    try:
        done = subprocess.run(
            [sys.executable, "-c", PROBE],
            capture_output=True,
            text=True,
            timeout=PROBE_TIMEOUT_S,
            env=os.environ.copy(),
        )
    except subprocess.TimeoutExpired:
        return f"the renderer ({shown}) did not start within {PROBE_TIMEOUT_S:.0f} s; fix: {fix}"
    if done.returncode == 0:
        return None
    lines = [line.strip() for line in done.stderr.splitlines() if line.strip()]
    cause = lines[-1] if lines else f"the probe process ended with exit code {done.returncode}"
    return f"the renderer ({shown}) cannot start: {cause}; fix: {fix}"


def _backend_chosen_before(backend: str) -> str | None:
    """MuJoCo picks its GL backend from MUJOCO_GL when it is first imported: where it was imported
    before rlpipe set ``MUJOCO_GL=osmesa`` (e.g. through torchrl, in a notebook that imports it
    first), this process renders with another backend than the probe (GLFW without a display
    aborts the process). The mismatch, in one line, or None."""
    mujoco = sys.modules.get("mujoco")
    context = getattr(mujoco, "GLContext", None)
    if context is None or backend not in ("osmesa", "egl"):
        return None
    used = context.__module__.rsplit(".", 1)[-1]
    if used == backend:
        return None
    return (
        f"MuJoCo was imported before MUJOCO_GL={backend} was set and renders with {used} in "
        f"this process; fix: import rlpipe before torchrl or mujoco, or set MUJOCO_GL={backend} "
        "before Python starts"
    )


def warn_skipped(problem: str) -> None:
    """One warning line on stderr (once per process and cause): the videos are skipped."""
    if problem not in _warned:
        _warned.add(problem)
        print(f"rlpipe: warning: videos skipped: {problem}", file=sys.stderr, flush=True)


def save_video(frames: list[np.ndarray], path: Path, fps: int) -> Path:
    """Write frames as an H.264 mp4 (imageio's ffmpeg), atomically."""
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp.mp4")
    try:
        with imageio.get_writer(
            tmp, fps=fps, codec="libx264", quality=7, macro_block_size=8, ffmpeg_log_level="error"
        ) as writer:
            for frame in frames:
                writer.append_data(frame)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def save_videos(clips: list[list[np.ndarray]], folder: Path, stem: str, fps: int) -> list[Path]:
    """Each clip as ``folder/<stem>-<i>.mp4``; a clip that cannot be written is skipped with a
    warning (a video never costs a run its result)."""
    paths = []
    for i, clip in enumerate(clips):
        try:
            paths.append(save_video(clip, folder / f"{stem}-{i}.mp4", fps))
        except Exception as err:  # noqa: BLE001 - any encoder failure: no video, same run
            warn_skipped(f"{stem}-{i}.mp4 could not be written ({type(err).__name__}: {err})")
    return paths
