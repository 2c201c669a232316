"""Scripted PD controllers, one per task, vectorized over a batch (numpy in, numpy out).

They prove the tasks are solvable and give a baseline: :func:`heuristic_action` maps observations
(N, obs_dim) to actions, int64 (N,) or, with ``continuous=True``, float32 (N, 2). The ``land``
controller is Gymnasium's ``heuristic`` for LunarLander-v3 (gymnasium.envs.box2d.lunar_lander),
vectorized, with its constants, on the same observation (tested action for action against it):
bench/heuristic_parity.py flies it on both simulators. The paper's tasks get a descent-rate
controller (direct landing) and a hover controller (stable control) built on the attitude servo.
"""

from __future__ import annotations

import numpy as np

from .paper import SCENE_PX, SPEED_SCALE

# ---------------------------------------------------------------- land (Gymnasium's heuristic)
# Gymnasium's constants, unchanged (observation units).
#: Target angle: 0.5 per unit of x offset and 1.0 per unit of vx, at most 0.4 rad (22 deg).
ANGLE_PER_X, ANGLE_PER_VX, MAX_TARGET_ANGLE = 0.5, 1.0, 0.4
#: Target height per unit of x offset.
HOVER_PER_X = 0.55
#: PD gains on angle and height errors.
ANGLE_GAIN, ANGULAR_DAMPING = 0.5, 1.0
HOVER_GAIN, VERTICAL_DAMPING = 0.5, 0.5
#: Dead band of the discrete controller and gain of the continuous one.
FIRE_THRESHOLD = 0.05
CONTINUOUS_GAIN = 20.0

# ---------------------------------------------------------------- the paper's tasks (px units)
#: Feet below the hull's reference point, px (0.51 units / 0.04): the height that can be lost.
FEET_BELOW_HULL_PX = 13.0
#: Descent profile: v(h) = -sqrt(TOUCHDOWN_SPEED^2 + 2 BRAKING h); half of the engine's net
#: 50 px/s^2 is kept in reserve, and 15 px/s at touchdown is half the paper's 30 px/s limit.
TOUCHDOWN_SPEED_PX = 15.0
BRAKING_PX = 25.0
#: Turn towards the target tilt unless within this tolerance (one step turns 0.5 deg).
TILT_TOLERANCE = np.deg2rad(1.0)
#: Hover: target vertical speed 0.5/s per px of altitude error, at most 30 px/s; target tilt
#: 0.002 rad per px of x offset and 0.01 rad per px/s of vx, at most 8 deg.
HOVER_RATE, MAX_HOVER_SPEED_PX = 0.5, 30.0
TILT_PER_PX, TILT_PER_SPEED, MAX_TILT = 0.002, 0.01, np.deg2rad(8.0)
#: Discrete action of (main engine on, turn): turn -1 right, 0 none, +1 left.
PAPER_ACTIONS = {
    (False, 0): 0,
    (True, 0): 1,
    (False, 1): 2,
    (False, -1): 3,
    (True, 1): 4,
    (True, -1): 5,
}
PAPER_ACTION_TABLE = np.array([[PAPER_ACTIONS[(bool(m), t)] for t in (-1, 0, 1)] for m in (0, 1)])


def _land(obs: np.ndarray, continuous: bool) -> np.ndarray:
    x, y, vx, vy, angle, omega = (obs[:, k] for k in range(6))
    legs_down = (obs[:, 6] > 0) | (obs[:, 7] > 0)
    angle_target = np.clip(x * ANGLE_PER_X + vx * ANGLE_PER_VX, -MAX_TARGET_ANGLE, MAX_TARGET_ANGLE)
    hover_target = HOVER_PER_X * np.abs(x)
    angle_todo = (angle_target - angle) * ANGLE_GAIN - omega * ANGULAR_DAMPING
    hover_todo = (hover_target - y) * HOVER_GAIN - vy * VERTICAL_DAMPING
    # On the ground: stop steering, only cushion the fall.
    angle_todo = np.where(legs_down, 0.0, angle_todo)
    hover_todo = np.where(legs_down, -vy * VERTICAL_DAMPING, hover_todo)
    if continuous:
        action = np.stack([hover_todo * CONTINUOUS_GAIN - 1, -angle_todo * CONTINUOUS_GAIN], axis=1)
        return np.clip(action, -1, 1).astype(np.float32)
    # Gymnasium's order of tests: the main engine first, then right (3), then left (1).
    action = np.zeros(obs.shape[0], dtype=np.int64)
    action = np.where(angle_todo > FIRE_THRESHOLD, 1, action)
    action = np.where(angle_todo < -FIRE_THRESHOLD, 3, action)
    fire_main = (hover_todo > np.abs(angle_todo)) & (hover_todo > FIRE_THRESHOLD)
    return np.where(fire_main, 2, action).astype(np.int64)


def _paper_action(fire: np.ndarray, turn: np.ndarray, continuous: bool) -> np.ndarray:
    if continuous:
        return np.stack([np.where(fire, 1.0, -1.0), -turn.astype(np.float64)], 1).astype(np.float32)
    return PAPER_ACTION_TABLE[fire.astype(np.int64), turn + 1].astype(np.int64)


def _turn_towards(tilt: np.ndarray, target: np.ndarray) -> np.ndarray:
    """-1 (turn right), 0 or +1 (turn left) to bring the tilt to its target."""
    error = target - tilt
    return np.where(error > TILT_TOLERANCE, 1, np.where(error < -TILT_TOLERANCE, -1, 0))


def _paper_tilt(obs: np.ndarray) -> np.ndarray:
    """Counter-clockwise tilt from upright, from (cos, sin) of the heading from the horizontal."""
    return np.arctan2(-obs[:, 5], obs[:, 6])


def _direct_landing(obs: np.ndarray, continuous: bool) -> np.ndarray:
    vy = obs[:, 1] * SPEED_SCALE
    height = np.maximum(obs[:, 8] * SCENE_PX - FEET_BELOW_HULL_PX, 0.0)
    descent = -np.sqrt(TOUCHDOWN_SPEED_PX**2 + 2 * BRAKING_PX * height)
    turn = _turn_towards(_paper_tilt(obs), np.zeros(obs.shape[0]))
    return _paper_action(vy < descent, turn, continuous)


def _stable_control(obs: np.ndarray, continuous: bool) -> np.ndarray:
    vx, vy = obs[:, 0] * SPEED_SCALE, obs[:, 1] * SPEED_SCALE
    x_offset = obs[:, 7] * SCENE_PX - SCENE_PX / 2
    y_offset = obs[:, 8] * SCENE_PX - SCENE_PX / 2
    target_vy = np.clip(-HOVER_RATE * y_offset, -MAX_HOVER_SPEED_PX, MAX_HOVER_SPEED_PX)
    # Thrust points along the hull: tilting counter-clockwise pushes left.
    tilt_target = np.clip(TILT_PER_PX * x_offset + TILT_PER_SPEED * vx, -MAX_TILT, MAX_TILT)
    turn = _turn_towards(_paper_tilt(obs), tilt_target)
    return _paper_action(vy < target_vy, turn, continuous)


CONTROLLERS = {"land": _land, "direct_landing": _direct_landing, "stable_control": _stable_control}


def heuristic_action(observation: np.ndarray, task: str, continuous: bool = False) -> np.ndarray:
    """Scripted actions for ``observation`` (N, obs_dim), or (obs_dim,) for a single lander."""
    if task not in CONTROLLERS:
        raise ValueError(f"task={task!r} is not allowed: expected one of {', '.join(CONTROLLERS)}")
    obs = np.asarray(observation, dtype=np.float64)
    single = obs.ndim == 1
    action = CONTROLLERS[task](obs[None] if single else obs, continuous)
    return action[0] if single else action


__all__ = ["heuristic_action"]
