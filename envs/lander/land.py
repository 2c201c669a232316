"""The ``land`` task: Gymnasium's LunarLander-v3, on the MuJoCo lander."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import options as opt
from . import terrain
from .task_base import (
    ANGLE,
    LEFT,
    MAIN,
    NUM_COMMANDS,
    OMEGA,
    RIGHT,
    VX,
    VZ,
    LanderState,
    LanderTask,
    Outcome,
    X,
    Z,
)

#: Control steps per second (Gymnasium's FPS).
FPS = 50
#: Box2D's start: x at the centre, z at the top of the viewport (H - H/4 = 10 above the pad).
START_Z = terrain.SCENE_HEIGHT - terrain.SCENE_HEIGHT / 4
#: Box2D's INITIAL_RANDOM: a random force of up to 1000 N per axis on the hull's centre of mass
#: during the first 1/50 s, which Gymnasium's reset steps before the first observation.
INITIAL_RANDOM_FORCE = 1000.0
#: Box2D's LEG_DOWN / SCALE: the observation's y is measured from this height above the pad.
LEG_DOWN = 18.0 / 30.0
#: Gymnasium's observation scales: x / (W/2), y / (H/2), v (W/2 or H/2) / FPS, 20 omega / FPS.
X_SCALE = terrain.SCENE_WIDTH / 2
Y_SCALE = terrain.SCENE_HEIGHT / 2
ANGULAR_VELOCITY_SCALE = 20.0 / FPS
#: Gymnasium's observation bounds (v3), except the angle's: it is not wrapped (as in Gymnasium),
#: so a lander spinning more than a turn passes Gymnasium's 2 pi (bench/soak.py counted 3,974
#: such observations in 5 million random-policy steps); and y's: Gymnasium does not end an
#: episode above the scene, so nothing bounds its height (the Box must hold every observation).
OBSERVATION_BOUND = np.array([2.5, np.inf, 10.0, 10.0, np.inf, 10.0, 1.0, 1.0], np.float32)
#: Gymnasium's reward: shaping potential weights, engine costs per frame, terminal rewards.
SHAPING_WEIGHT = 100.0  # per unit of distance, of speed and of |angle| (observation units)
LEG_CONTACT_REWARD = 10.0  # per leg on the ground
MAIN_ENGINE_COST = 0.30  # per frame at full main throttle
SIDE_ENGINE_COST = 0.03  # per frame at full side throttle
CRASH_REWARD = -100.0  # the hull touched the ground, or the lander left the scene
REST_REWARD = 100.0  # came to rest
#: Leaving the scene: |x_obs| >= 1, Gymnasium's only bound (it has none above the scene).
SCENE_SIDE = 1.0
#: The top of Gymnasium's observation box (y_obs = 2.5), which draws the scene's top in reports
#: (rlpipe.landings); not an end.
SCENE_TOP = 2.5
#: At rest: Box2D's sleep test, which ends Gymnasium's episodes ("not self.lander.awake"): every
#: body of the lander's island (hull and both legs) moves its centre of mass slower than
#: 0.01 units/s and turns slower than 2 deg/s for 0.5 s (b2_linearSleepTolerance,
#: b2_angularSleepTolerance, b2_timeToSleep). It asks nothing of the legs' contacts.
REST_SPEED = 0.01
REST_ANGULAR_SPEED = np.deg2rad(2.0)
REST_STEPS = FPS // 2
#: Half width of the pad between the flags (lander.xml's pad box).
PAD_HALF_WIDTH = 2.0
#: Gymnasium's gravity bounds: -12 < gravity < 0.
GRAVITY_LIMIT = -12.0
#: Continuous actions (Gymnasium): the main engine fires for a0 > 0 at 50..100 % throttle; a side
#: engine fires for |a1| > 0.5 at 50..100 %.
MIN_THROTTLE = 0.5
SIDE_DEAD_ZONE = 0.5
#: The observation is (q - OFFSET) * SCALE of q = (x, z, vx, vz, angle, omega, left, right);
#: the first six are these columns of the state's (qpos, qvel).
OBS_COLUMNS = np.array([X, Z, VX, VZ, ANGLE, OMEGA])
OBS_OFFSET = np.array([0.0, LEG_DOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
OBS_SCALE = np.array(
    [1 / X_SCALE, 1 / Y_SCALE, X_SCALE / FPS, Y_SCALE / FPS, 1.0, ANGULAR_VELOCITY_SCALE, 1.0, 1.0]
)
#: Columns of the reward components.
SHAPING, MAIN_COST, SIDE_COST, CRASH, OUT_OF_SCENE, REST = range(6)
#: The shaping potential's weights of distance, speed, |angle| and the two leg contacts.
SHAPING_TERM_WEIGHTS = np.array(
    [-SHAPING_WEIGHT, -SHAPING_WEIGHT, -SHAPING_WEIGHT, LEG_CONTACT_REWARD, LEG_CONTACT_REWARD]
)
#: Cost per frame of each engine at full throttle (main, left, right): command columns 0..2.
ENGINE_COSTS = np.array([-MAIN_ENGINE_COST, -SIDE_ENGINE_COST, -SIDE_ENGINE_COST])


class LandTask(LanderTask):
    """Land on the pad: Gymnasium's LunarLander-v3 rewards, ends and observation.

    ## Description
    The lecture's lunar lander: bring the MuJoCo lander (Box2D's masses, engine forces and
    scale) from the top of the scene to rest on the pad between the flags, over seeded uneven
    terrain, with Box2D's random engine dispersion and optional wind.

    ## Action Space
    ``Discrete(4)``: 0 nothing, 1 left engine (pushes left, turns counter-clockwise), 2 main
    engine, 3 right engine. With ``continuous=True``, ``Box(-1, 1, (2,))`` with Gymnasium's
    semantics: main engine off for ``a0 <= 0``, else at 50..100 % throttle; left engine for
    ``a1 < -0.5``, right engine for ``a1 > 0.5``, at 50..100 %.

    ## Observation Space
    8 floats, Gymnasium's normalization: ``x / 10``, ``(z - 0.6) / 6.67`` (0.6 = LEG_DOWN, so about
    0 when standing on the pad), ``vx * 10 / 50``, ``vz * 6.67 / 50``, the angle (rad,
    counter-clockwise, not wrapped), ``20 * omega / 50``, left and right leg contact (0/1).

    ## Rewards
    Components ``shaping`` (difference of the potential -100 distance -100 speed -100 |angle|
    +10 per leg on the ground, in observation units), ``main_engine`` (-0.3 per frame at full
    throttle), ``side_engine`` (-0.03), and the terminal ``crash`` (-100: the hull touched the
    ground), ``out_of_scene`` (-100) and ``rest`` (+100). A terminal reward replaces the step's
    other components, as in Gymnasium.

    ## Starting State
    At rest at the top centre (x = 0, z = 10), legs extended, then, as Gymnasium's reset does,
    one control step with Box2D's random force of up to 1000 N per axis on the hull's centre of
    mass (at most 4 units/s, and a little spin: the centre of mass of the hull is not the
    lander's); the first observation follows that step. New seeded terrain each episode.

    ## Episode End
    Terminated on a crash (the hull touches the ground), on leaving the scene (|x_obs| >= 1; as
    in Gymnasium, nothing bounds the height) or at rest (Box2D's sleep test: the hull and both
    legs move slower than 0.01 units/s and turn slower than 2 deg/s for 0.5 s). Truncated at
    ``max_steps``. Success ("landed"): at rest with both feet on the pad, between the flags.

    ## Arguments
    ``max_steps`` (1000), ``gravity`` (-10, in (-12, 0)), ``enable_wind`` (False), ``wind_power``
    (15 N, in [0, 20]), ``turbulence_power`` (1.5 N m, in [0, 2]), ``fuel_capacity`` (None:
    unlimited, as in Gymnasium; else seconds of full main-engine burn before the episode ends).
    """

    name = "land"
    control_dt = 1.0 / FPS
    observation_dim = 8
    uneven_terrain = True
    engine_dispersion = True
    component_names = ("shaping", "main_engine", "side_engine", "crash", "out_of_scene", "rest")
    observation_names = ("x", "y", "vx", "vy", "angle", "angular_velocity", "left_leg", "right_leg")
    action_names = ("nothing", "left_engine", "main_engine", "right_engine")
    #: Discrete action -> commands (main, left, right, turn rate).
    action_table = np.array(
        [[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    )
    defaults = {
        "max_steps": 1000,
        "gravity": -10.0,
        "enable_wind": False,
        "wind_power": 15.0,
        "turbulence_power": 1.5,
        "fuel_capacity": None,
    }

    def _check_gravity(self, value: Any) -> float:
        return opt.check_real("gravity", value, GRAVITY_LIMIT, 0.0, open_low=True, open_high=True)

    def _configure(self, values: dict[str, Any]) -> None:
        self._prev_shaping = np.zeros(self.num_envs)
        self._rest_steps = np.zeros(self.num_envs, dtype=np.int64)
        self.total_mass = 0.0

    def _continuous_commands(self, action: np.ndarray) -> np.ndarray:
        commands = np.zeros((self.num_envs, NUM_COMMANDS))
        main = action[:, 0]
        commands[:, MAIN] = np.where(
            main > 0.0, (np.clip(main, 0.0, 1.0) + 1.0) * MIN_THROTTLE, 0.0
        )
        lateral = action[:, 1]
        power = np.where(np.abs(lateral) > SIDE_DEAD_ZONE, np.clip(np.abs(lateral), 0.5, 1.0), 0.0)
        commands[:, LEFT] = np.where(lateral < 0.0, power, 0.0)
        commands[:, RIGHT] = np.where(lateral > 0.0, power, 0.0)
        return commands

    def bind(self, total_mass: float) -> dict[str, float]:
        self.total_mass = total_mass
        # lander.xml's engines are Box2D's; the attitude servo belongs to the paper's tasks.
        return {"attitude_gain": 0.0}

    def draw_start(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        heights = terrain.terrain_heights(rng)
        return np.array([0.0, START_Z, 0.0, 0.0, 0.0]), np.zeros(5), heights

    def draw_push(self, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(-INITIAL_RANDOM_FORCE, INITIAL_RANDOM_FORCE, size=2)

    @staticmethod
    def observe(state: LanderState) -> tuple[np.ndarray, np.ndarray]:
        """Gymnasium's 8 observation entries (float32) and the same in float64."""
        q = np.concatenate([state.q.take(OBS_COLUMNS, axis=1), state.legs], axis=1)
        q -= OBS_OFFSET
        q *= OBS_SCALE
        return q.astype(np.float32), q

    @staticmethod
    def shaping(obs: np.ndarray) -> np.ndarray:
        """Gymnasium's shaping potential of (float64) observations."""
        lengths = np.hypot(obs[:, 0:4:2], obs[:, 1:4:2])  # |(x, y)| and |(vx, vy)|
        terms = np.concatenate([lengths, np.abs(obs[:, 4:5]), obs[:, 6:8]], axis=1)
        # A row-wise reduction (not a matmul): the same rounding whatever the batch size.
        return np.add.reduce(terms * SHAPING_TERM_WEIGHTS, axis=1)

    def start(self, index: np.ndarray, state: LanderState) -> np.ndarray:
        obs, obs64 = self.observe(state)
        self._prev_shaping[index] = self.shaping(obs64)
        self._rest_steps[index] = 0
        return obs

    def step(
        self, state: LanderState, commands: np.ndarray, at_time_limit: np.ndarray
    ) -> tuple[np.ndarray, Outcome]:
        # Few and large numpy operations, and the rarely needed ones only when needed: at small
        # N each costs about a microsecond whatever its size.
        obs, o = self.observe(state)
        shaping = self.shaping(o)
        costs = commands[:, MAIN : RIGHT + 1] * ENGINE_COSTS
        components = np.zeros((self.num_envs, len(self.component_names)), dtype=np.float32)
        components[:, SHAPING] = shaping - self._prev_shaping
        components[:, MAIN_COST] = costs[:, 0]
        components[:, SIDE_COST] = costs[:, 1] + costs[:, 2]
        self._prev_shaping = shaping

        crashed = state.hull
        failed = crashed | (np.abs(o[:, 0]) >= SCENE_SIDE)
        # Box2D's sleep test; the hull's speed first: while every lander flies, nobody is slow
        # and the bodies' speeds are not worth computing.
        qvel = state.qvel
        slow = (np.abs(qvel[:, 0]) < 2 * REST_SPEED) & (np.abs(qvel[:, 1]) < 2 * REST_SPEED)
        if np.count_nonzero(slow):
            speeds, turn_rates = state.body_speeds()
            still = (speeds < REST_SPEED).all(axis=1) & (turn_rates < REST_ANGULAR_SPEED).all(
                axis=1
            )
            self._rest_steps = np.where(still, self._rest_steps + 1, 0)
            rest = (self._rest_steps >= REST_STEPS) & ~failed
            terminal = failed | rest
        else:
            self._rest_steps.fill(0)
            rest = slow
            terminal = failed
        success = rest
        if np.count_nonzero(terminal):
            # A terminal reward replaces the step's other components, as in Gymnasium.
            components[terminal, :CRASH] = 0.0
            components[crashed, CRASH] = CRASH_REWARD
            components[failed & ~crashed, OUT_OF_SCENE] = CRASH_REWARD
            components[rest, REST] = REST_REWARD
            if rest.any():
                feet_x, _ = state.feet()
                on_pad = np.abs(feet_x) <= PAD_HALF_WIDTH
                success = rest & on_pad[:, 0] & on_pad[:, 1]
        return obs, Outcome(components=components, terminated=terminal, success=success)

    def observation_bounds(self) -> np.ndarray:
        return OBSERVATION_BOUND
