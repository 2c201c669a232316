"""`rlpipe record RUN_DIR [episodes=N] [checkpoint=C] [out=FILE]`: one mp4 of N test episodes of
a checkpoint's greedy policy, each frame labelled with the episode, the step and the return so
far, each episode's last frame held with its outcome; and `rlpipe play RUN_DIR`: the same
episodes in MuJoCo's interactive viewer where a display exists.

The episodes are `rlpipe eval RUN_DIR episodes=N`'s (the run's test stream, as many worlds at
once as eval.num_envs allows). Where MuJoCo's renderer cannot start (rlpipe.run.video's probe)
`rlpipe record` ends with that one line and exit 2 before any frame; the mp4 is written to a
temporary file renamed at the end, so a failure leaves no partial file.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import torch
from PIL import Image, ImageDraw, ImageFont
from tensordict import TensorDictBase

from rlpipe.config import RlpipeError
from rlpipe.envs import LanderEnv
from rlpipe.run import video, worlds

from .policies import checkpoint_policy, run_checkpoint

HOLD_SECONDS = 1.0
"""How long an episode's last frame stays, with its outcome, before the next episode."""
TEXT_COLOUR, SHADE = (255, 255, 255), (0, 0, 0)


def _policy_env(run_dir: str, episodes: int, checkpoint: str, command: str):
    cfg, payload = run_checkpoint(run_dir, checkpoint)
    if cfg.env.name != "lander":
        raise RlpipeError(
            f"rlpipe {command} needs a MuJoCo env (the lander); run {run_dir!r} is on env "
            f"{cfg.env.name!r}, which MuJoCo does not draw"
        )
    env = worlds.episodes_env(cfg, "test", episodes)
    return cfg, payload, env, checkpoint_policy(cfg, payload, env)


def label(frame: np.ndarray, lines: list[str]) -> np.ndarray:
    """The frame with ``lines`` of text drawn at its top left on a dark band."""
    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=max(12, frame.shape[0] // 28))
    y = 4
    for line in lines:
        left, top, right, bottom = draw.textbbox((6, y), line, font=font)
        draw.rectangle((left - 3, top - 2, right + 3, bottom + 2), fill=SHADE)
        draw.text((6, y), line, fill=TEXT_COLOUR, font=font)
        y = bottom + 6
    return np.asarray(image)


def outcome(success: bool, truncated: bool, total: float) -> str:
    what = "success" if success else ("time limit" if truncated else "ended without success")
    return f"{what}: return {total:.1f}"


def record_run(
    run_dir: str, episodes: int = 1, checkpoint: str = "delivered", out: str | None = None
) -> tuple[Path, int]:
    """Write the mp4; returns its path and its number of frames."""
    cfg, payload, env, policy = _policy_env(run_dir, episodes, checkpoint, "record")
    try:
        problem = video.renderer_problem()
        if problem:
            raise RlpipeError(f"rlpipe record cannot render: {problem}")
        target = Path(out) if out else _default_out(run_dir, payload, episodes)
        if target.suffix.lower() != ".mp4" or target.is_dir():
            raise RlpipeError(f"out={str(target)!r} is not allowed; allowed: a file name FILE.mp4")
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f".{target.stem}.tmp.mp4")
        try:
            count = _write(env, policy, episodes, tmp)
            tmp.replace(target)
        finally:
            tmp.unlink(missing_ok=True)
    finally:
        env.close()
    return target, count


def _default_out(run_dir: str, payload: dict, episodes: int) -> Path:
    kind, frames = payload.get("kind", "step"), payload["frames"]
    return Path(run_dir) / "videos" / f"record-{kind}_{frames}-{episodes}ep.mp4"


def _write(env: LanderEnv, policy, episodes: int, path: Path) -> int:
    import imageio.v2 as imageio

    hold = max(1, round(HOLD_SECONDS * env.render_fps))
    count = 0
    with imageio.get_writer(
        path, fps=env.render_fps, codec="libx264", quality=7, macro_block_size=8,
        ffmpeg_log_level="error",
    ) as writer:  # fmt: skip
        for clip in _episode_frames(env, policy, episodes, hold):
            for frame in clip:
                writer.append_data(frame)
                count += 1
    return count


@torch.no_grad()
def _episode_frames(env: LanderEnv, policy, episodes: int, hold: int):
    """Per episode, its labelled frames: the start, one after each step (the last one shows how
    it ended) and ``hold`` copies of the last with the outcome. Each world of the batch plays
    one episode per round, as in rlpipe.run.evaluate."""
    n, done_so_far = env.batch_size[0], 0
    while done_so_far < episodes:
        take = min(n, episodes - done_so_far)
        td = env.reset()
        clips = [[] for _ in range(take)]
        totals = np.zeros(take)
        active = np.ones(take, dtype=bool)
        for i in range(take):
            clips[i].append(_frame(env, i, done_so_far + i, episodes, 0, 0.0))
        steps = 0
        while active.any():
            td = env.step(policy(td))
            steps += 1
            nxt = td["next"]
            reward = nxt["reward"].reshape(-1)[:take].double().numpy()
            done = nxt["done"].reshape(-1)[:take].numpy()
            for i in np.flatnonzero(active):
                totals[i] += reward[i]
                frame = _frame(env, i, done_so_far + i, episodes, steps, totals[i])
                clips[i].append(frame)
                if done[i]:
                    success = bool(nxt["success"].reshape(-1)[i])
                    truncated = bool(nxt["truncated"].reshape(-1)[i])
                    ending = outcome(success, truncated, totals[i])
                    last = label(env.render(i), [*_lines(done_so_far + i, episodes, steps,
                                                          totals[i]), ending])  # fmt: skip
                    clips[i] += [last] * hold
                    active[i] = False
            td = env.maybe_reset(env.step_mdp(td)) if active.any() else td
        yield from clips
        done_so_far += take


def _lines(episode: int, episodes: int, step: int, total: float) -> list[str]:
    return [f"episode {episode + 1}/{episodes}  step {step}  return {total:.1f}"]


def _frame(env: LanderEnv, i: int, episode: int, episodes: int, step: int, total: float):
    return label(env.render(i), _lines(episode, episodes, step, total))


def play_run(run_dir: str, episodes: int = 1, checkpoint: str = "delivered") -> int:
    """The test episodes in MuJoCo's passive viewer at the task's own rate; one line (exit 2)
    where there is no display. Returns the exit code."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise RlpipeError(
            "rlpipe play needs a display (DISPLAY is not set); allowed: a desktop session or "
            "ssh -X, or `rlpipe record RUN_DIR` for an mp4 of the same episodes"
        )
    cfg, _, env, policy = _policy_env(run_dir, 1, checkpoint, "play")
    try:
        import mujoco.viewer

        from rlpipe.envs.lander.render import make_renderer

        scene = make_renderer(env.batch)
        scene.update(0, env.batch.last_commands)
        try:
            viewer = mujoco.viewer.launch_passive(scene.model, scene.data)
        except Exception as err:  # noqa: BLE001 - no GLFW window here: say why, in one line
            first = str(err).strip().splitlines()
            raise RlpipeError(
                f"MuJoCo's viewer cannot open a window ({first[0] if first else err}); allowed: "
                "a display with OpenGL (unset MUJOCO_GL=osmesa/egl), or rlpipe record"
            ) from None
        with viewer:
            with viewer.lock():  # the camera the videos use: the whole scene
                viewer.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
                viewer.cam.fixedcamid = scene.model.camera(scene.camera).id
            _play(env, policy, scene, viewer, episodes)
    finally:
        env.close()
    return 0


@torch.no_grad()
def _play(env: LanderEnv, policy, scene, viewer, episodes: int) -> None:
    period, played = 1.0 / env.render_fps, 0
    td: TensorDictBase = env.reset()
    while viewer.is_running() and played < episodes:
        start = time.perf_counter()
        td = env.step(policy(td))
        with viewer.lock():
            scene.update(0, env.batch.last_commands)
        viewer.sync()
        if bool(td["next", "done"].reshape(-1)[0]):
            played += 1
            time.sleep(HOLD_SECONDS)
        td = env.maybe_reset(env.step_mdp(td))
        time.sleep(max(0.0, period - (time.perf_counter() - start)))
