"""The walking task: the lecture's Cartoon Walker (actions, abstraction, rewards) on the MuJoCo
walker. A task never touches MuJoCo: :class:`~.core.WalkerBatch` steps the physics and hands the
task numpy arrays of the whole batch (vectorized over the N walkers)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import cartoon_walker as cartoon
from ..lander import options as opt
from .abstraction import (
    ACTION_NAMES,
    BAD_STATES,
    HIP_SWING,
    LIFT_UP,
    NUM_STATES,
    decode_targets,
    state_of_targets,
    targets_of_states,
)
from .physics import (
    BODIES,
    JOINTS,
    LEFT_ANKLE,
    LEFT_HIP,
    LEFT_LIFT,
    PITCH,
    RIGHT_ANKLE,
    RIGHT_HIP,
    RIGHT_LIFT,
    SERVO_JOINTS,
    X,
    Z,
)

#: Seconds per action: a toggled joint moves to its new target under physics for this long. A
#: stroke (the torso carried over the standing foot) takes about 0.45 s, because the hips' torque
#: bound (what one flat foot carries, walker.xml) limits the torso's acceleration. With 0.25 s a
#: stroke spilled into the next action: the legs were at their targets after only 78 % of
#: random actions, the 16-state abstraction stopped being Markov, and policy iteration on the
#: estimated model chose swinging the lifted leg to and fro (it earned the stroke's tail); with
#: 0.5 s after 99.6 % (``abstraction.count_transitions`` measures it, as the tests do).
CONTROL_DT = 0.5
#: The lecture's actions flip these bits of the 16-state index (see cartoon_walker.py).
TOGGLES = np.array(cartoon.TOGGLES)
NUM_ACTIONS = len(TOGGLES)
#: Rewards: a stroke of the nominal length (both hips swung by HIP_SWING) earns the Cartoon
#: Walker's stroke reward, so returns compare with the cartoon's; a fall costs its penalty.
STROKE_REWARD = cartoon.STROKE_REWARD
FALL_PENALTY = cartoon.FALL_PENALTY
COMPONENT_NAMES = ("progress", "fall")
#: A fall: the torso more than FALL_DROP below its standing height (lifting both legs drops it
#: by about LIFT_UP, see abstraction.py) or pitched by more than FALL_PITCH either way.
FALL_DROP = 0.07
FALL_PITCH = 0.5
DEFAULT_MAX_STEPS = 100
"""The Cartoon Walker's time limit too: 12.5 cycles of the lecture's 8-step gait (50 s)."""
DEFAULT_START_STATE = cartoon.DEFAULT_START
#: Seeded variation, drawn per walker at every reset: the ground's sliding friction, each body's
#: mass (and inertia) as a factor of walker.xml's, and the start pose's hip angles (rad).
FRICTION_RANGE = (0.6, 1.2)
MASS_SCALE_RANGE = (0.9, 1.1)
START_HIP_NOISE = 0.03
#: Feet start this far above the ground (m): no initial penetration to push the walker up.
START_CLEARANCE = 0.002
OBSERVATIONS = ("joints", "index")
JOINT_OBSERVATION_NAMES = (
    "height",
    "pitch",
    "vx",
    "vz",
    "pitch_rate",
    "right_lift",
    "right_hip",
    "left_lift",
    "left_hip",
    "right_lift_rate",
    "right_hip_rate",
    "left_lift_rate",
    "left_hip_rate",
    "right_lift_target",
    "right_hip_target",
    "left_lift_target",
    "left_hip_target",
    "right_contact",
    "left_contact",
)
#: Torso columns of the joints observation: height (re standing), pitch, then their rates.
_TORSO_VELOCITY = np.array([X, Z, PITCH])
#: Servo columns of qpos (right lift, right hip, left lift, left hip) in target units.
SERVO_SCALE = np.array([1 / LIFT_UP, 1 / HIP_SWING, 1 / LIFT_UP, 1 / HIP_SWING])


class WalkTask:
    """Walk forward: the lecture's Cartoon Walker on the MuJoCo walker (walker.xml).

    ## Description
    A planar two-legged walker (torso on x, z and pitch joints; each leg a hip hinge, a lift
    slide and an ankle held parallel to the torso) walks along a flat floor. Each leg's servos
    hold one of the lecture's four positions, 0 back-down, 1 back-up, 2 forward-up,
    3 forward-down: the 16-state index ``s = 4 * L + R`` of ``envs/cartoon_walker.py``. The
    lecture's gait 1 2 3 7 4 8 12 13 walks (a stroke: the standing leg swings back while the
    other is up).

    ## Action Space
    ``Discrete(4)``, the lecture's: 0 right leg up/down, 1 right back/forward, 2 left up/down,
    3 left back/forward; each toggles one joint target (``s XOR (1, 3, 4, 12)[a]``) and the
    joint then moves under physics for ``CONTROL_DT`` = 0.5 s. With ``continuous=True``,
    ``Box(-1, 1, (4,))``: the four targets (right lift, right hip, left lift, left hip), -1 down
    or back, +1 up or forward (the discrete positions are the corners).

    ## Observation Space
    ``observation="joints"`` (default): 19 float32, ``JOINT_OBSERVATION_NAMES``: torso height
    re standing (m), pitch (rad), vx, vz (m/s), pitch rate (rad/s); lift and hip positions and
    rates in units of ``LIFT_UP`` m and ``HIP_SWING`` rad; the four targets in [-1, 1]; feet
    contacts (0/1). ``observation="index"``: the 16-state index of the legs' targets, the
    lecture's abstraction (thresholded at 0 for continuous targets).

    ## Rewards
    ``progress``: the torso's forward displacement in the step times ``reward_per_metre``
    (``STROKE_REWARD`` / nominal stroke ``2 leg_length sin HIP_SWING`` = 10 / 0.178 m, so 56 per
    metre); ``fall``: ``FALL_PENALTY`` (-10) on the step the walker falls.

    ## Starting State
    The legs in ``start_state`` (default 0: both back and down), feet on the ground, at rest,
    hip angles perturbed by up to ``START_HIP_NOISE``; the ground's friction in
    ``FRICTION_RANGE`` and every body's mass scaled by a factor in ``MASS_SCALE_RANGE``
    (``vary_physics=True``), all drawn from the walker's own generator.

    ## Episode End
    Terminated on a fall: torso more than ``FALL_DROP`` = 0.07 m below standing height (as when
    both legs are up) or pitched beyond ``FALL_PITCH`` = 0.5 rad. Truncated at ``max_steps``
    (outside the physics).

    ## Arguments
    ``num_envs``, ``continuous`` (False), ``observation`` ("joints" or "index"), ``max_steps``
    (100), ``start_state`` (0; any of the 12 states with a leg down), ``vary_physics`` (True).
    """

    defaults: dict[str, Any] = {
        "max_steps": DEFAULT_MAX_STEPS,
        "start_state": DEFAULT_START_STATE,
        "vary_physics": True,
    }
    component_names = COMPONENT_NAMES
    action_names = ACTION_NAMES
    num_actions = NUM_ACTIONS

    def __init__(
        self,
        num_envs: int,
        continuous: bool = False,
        observation: str = "joints",
        **options: Any,
    ) -> None:
        opt.check_known("walk", options, tuple(self.defaults))
        values = {**self.defaults, **options}
        self.num_envs = opt.check_int("num_envs", num_envs, 1)
        self.continuous = opt.check_bool("continuous", continuous)
        if observation not in OBSERVATIONS:
            raise ValueError(
                f"observation={observation!r} is not allowed: expected one of "
                f"{', '.join(OBSERVATIONS)}"
            )
        self.observation = observation
        self.max_steps = opt.check_int("max_steps", values["max_steps"], 1)
        start = values["start_state"]
        allowed = [s for s in range(NUM_STATES) if s not in BAD_STATES]
        if isinstance(start, bool) or start not in allowed:
            raise ValueError(
                f"start_state={start!r} is not allowed: expected a state 0..15 with a leg down "
                f"(not {', '.join(map(str, BAD_STATES))})"
            )
        self.start_state = int(start)
        self.vary_physics = opt.check_bool("vary_physics", values["vary_physics"])
        self.observation_names = JOINT_OBSERVATION_NAMES if observation == "joints" else ("state",)

    @property
    def observation_dim(self) -> int:
        return len(JOINT_OBSERVATION_NAMES) if self.observation == "joints" else 1

    def bind(self, leg_length: float, foot_radius: float) -> None:
        """Learn the walker's geometry (from walker.xml, through the physics)."""
        self.leg_length = leg_length
        self.foot_radius = foot_radius
        self.nominal_stroke = 2.0 * leg_length * np.sin(HIP_SWING)
        self.reward_per_metre = STROKE_REWARD / self.nominal_stroke
        #: Torso height standing on a leg swung by HIP_SWING (the lowest of a normal gait).
        self.standing_height = foot_radius + leg_length * np.cos(HIP_SWING)
        self.fall_height = self.standing_height - FALL_DROP

    # ------------------------------------------------------------ actions
    def check_action(self, action: Any) -> np.ndarray:
        """``action`` as a validated array (ValueError naming what is wrong)."""
        n, action = self.num_envs, np.asarray(action)
        if self.continuous:
            if action.shape != (n, NUM_ACTIONS) or action.dtype.kind != "f":
                raise ValueError(
                    f"action must be a float array of shape ({n}, {NUM_ACTIONS}) in [-1, 1], "
                    f"got dtype {action.dtype} and shape {action.shape}"
                )
            # abs() > 1 is False for NaN, so test "not within" instead.
            if not (np.abs(action) <= 1.0).all():
                raise ValueError(f"action must be finite and in [-1, 1], got {action.tolist()}")
            return action
        if action.shape != (n,) or action.dtype.kind not in "iu":
            raise ValueError(
                f"action must be an integer array of shape ({n},) in 0..{NUM_ACTIONS - 1}, "
                f"got dtype {action.dtype} and shape {action.shape}"
            )
        if action.min() < 0 or action.max() >= NUM_ACTIONS:
            raise ValueError(f"action must be in 0..{NUM_ACTIONS - 1}, got {action.tolist()}")
        return action

    def targets(self, action: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Servo targets (N, 4) in [-1, 1] and the 16-state index (N,) after a checked action
        in the index ``state`` (N,) of the current targets."""
        if self.continuous:
            encoded = action.astype(np.float64)
            return encoded, state_of_targets(encoded)
        state = state ^ TOGGLES[action]
        return targets_of_states(state), state

    # ------------------------------------------------------------ episodes
    def draw_start(self, rng: np.random.Generator) -> tuple[np.ndarray, float, np.ndarray]:
        """(hip perturbations (2,) right, left; ground friction or None; mass factors per body
        (len(BODIES),)) of a new episode, drawn from ``rng``: friction and masses first (only
        with ``vary_physics``), then the hips."""
        friction, mass_scale = None, np.ones(len(BODIES))
        if self.vary_physics:
            friction = rng.uniform(*FRICTION_RANGE)
            mass_scale = rng.uniform(*MASS_SCALE_RANGE, size=len(BODIES))
        hips = rng.uniform(-START_HIP_NOISE, START_HIP_NOISE, size=2)
        return hips, friction, mass_scale

    def start_pose(self, hip_noise: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(qpos (k, 9), encoded targets (k, 4)) of walkers in ``start_state`` with hip
        perturbations ``hip_noise`` (k, 2): feet parallel to the ground, the lower one just
        above it."""
        k = len(hip_noise)
        encoded = np.tile(targets_of_states(np.array([self.start_state])), (k, 1))
        servo = decode_targets(encoded)
        qpos = np.zeros((k, len(JOINTS)))
        qpos[:, SERVO_JOINTS] = servo
        qpos[:, [RIGHT_HIP, LEFT_HIP]] += hip_noise
        qpos[:, [RIGHT_LIFT, LEFT_LIFT]] = np.maximum(qpos[:, [RIGHT_LIFT, LEFT_LIFT]], 0.0)
        # Ankles at minus the hips (the parallel-foot coupling), feet flat.
        qpos[:, [RIGHT_ANKLE, LEFT_ANKLE]] = -qpos[:, [RIGHT_HIP, LEFT_HIP]]
        hips, lifts = qpos[:, [RIGHT_HIP, LEFT_HIP]], qpos[:, [RIGHT_LIFT, LEFT_LIFT]]
        feet = self.foot_radius + (self.leg_length - lifts) * np.cos(hips)
        qpos[:, Z] = feet.max(axis=1) + START_CLEARANCE
        return qpos, encoded

    def observe(
        self,
        qpos: np.ndarray,
        qvel: np.ndarray,
        encoded: np.ndarray,
        state: np.ndarray,
        contacts: np.ndarray,
    ) -> np.ndarray:
        """The observation (N, 19) float32 or the index (N,) int64."""
        if self.observation == "index":
            return state.astype(np.int64)
        out = np.empty((len(qpos), len(JOINT_OBSERVATION_NAMES)), dtype=np.float32)
        out[:, 0] = qpos[:, Z] - self.standing_height
        out[:, 1] = qpos[:, PITCH]
        out[:, 2:5] = qvel[:, _TORSO_VELOCITY]
        out[:, 5:9] = qpos[:, SERVO_JOINTS] * SERVO_SCALE
        out[:, 9:13] = qvel[:, SERVO_JOINTS] * SERVO_SCALE
        out[:, 13:17] = encoded
        out[:, 17:19] = contacts
        return out

    def outcome(self, qpos: np.ndarray, x_before: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reward components (N, 2) float32 and terminated (N,) after a step."""
        fallen = (qpos[:, Z] < self.fall_height) | (np.abs(qpos[:, PITCH]) > FALL_PITCH)
        components = np.empty((len(qpos), len(COMPONENT_NAMES)), dtype=np.float32)
        components[:, 0] = (qpos[:, X] - x_before) * self.reward_per_metre
        components[:, 1] = np.where(fallen, FALL_PENALTY, 0.0)
        return components, fallen

    def observation_bounds(self) -> np.ndarray:
        """Bounds of the joints observation (float32, for Gymnasium's Box)."""
        bound = np.full(len(JOINT_OBSERVATION_NAMES), np.inf, dtype=np.float32)
        bound[13:] = 1.0  # targets and contacts
        return bound
