"""Benchmark of the MuJoCo lander: random-policy env steps per second, and the design measurements.

All in one run (``.venv/bin/python -m bench.bench_lander_env``), written to bench/results.md:

(a) ``LanderEnv`` with N = 1, 16, 256 through a TorchRL rollout and through a ``Collector``;
(b) Gymnasium's LunarLander-v3 (Box2D) in a plain Python loop;
(c) TorchRL's ``GymEnv("LunarLander-v3")``, rollout and Collector;
(d) the ceiling: the same MJCF (each lander's model with its own terrain) stepped open-loop by
    ``mujoco.rollout`` on the same threads, 16 control steps of random controls per call, converted
    to env steps (physics steps / frame skip); and (d'), the same open-loop steps through
    ``mujoco.batch``, the engine the env steps with;

and the measurements behind the design: the stepping engine (``mujoco.rollout`` against
``mujoco.batch``, per control step and open-loop), the timestep (heuristic outcomes, free-fall
error and cost per timestep), the terrain representation (boxes, mocap boxes, heightfield), the
terrain boxes' bounding volumes and the thread count for small batches. Every figure is the best
of a few repeats (the machine is shared).
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

import gymnasium as gym
import mujoco
import numpy as np
import torch
from mujoco import rollout
from torchrl.collectors import Collector
from torchrl.envs import GymEnv

import rlpipe  # noqa: F401  (MUJOCO_GL, Gymnasium ids)
from bench.common import markdown_table, write_section
from rlpipe.envs import LanderEnv
from rlpipe.envs.lander import physics as lander_physics
from rlpipe.envs.lander import terrain
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.heuristic import heuristic_action
from rlpipe.scale.collectors import IN_PROCESS_COLLECTOR_OPTIONS

COMMAND = ".venv/bin/python -m bench.bench_lander_env"
BATCH_SIZES = (1, 16, 256)
REPEATS = 5
ROLLOUT_FRAMES = {1: 4000, 16: 16_000, 256: 51_200}
COLLECTOR_BATCHES = 4
TIMESTEPS = (0.01, 0.005, 0.0025, 0.001)  # the last is the reference
HEURISTIC_EPISODES = 100
GOAL_CEILING, GOAL_BOX2D, GOAL_GYMENV = 0.60, 4.0, 1.0
ENGINE_STUDY_ENVS = (1, 256)


def best_rate(run: Callable[[], int]) -> float:
    """Best frames/s of ``run`` (which returns its frame count) over REPEATS, after a warm-up."""
    run()
    best = 0.0
    for _ in range(REPEATS):
        start = time.perf_counter()
        frames = run()
        best = max(best, frames / (time.perf_counter() - start))
    return best


def timed(run: Callable[[], int]) -> Callable[[], tuple[int, float]]:
    """``run`` (returning its frame count) as a workload returning (frames, seconds)."""

    def workload() -> tuple[int, float]:
        start = time.perf_counter()
        frames = run()
        return frames, time.perf_counter() - start

    return workload


def rollout_workload(env, frames: int) -> Callable[[], tuple[int, float]]:
    steps = frames // env.batch_size.numel()
    return timed(lambda: env.rollout(steps, break_when_any_done=False).numel())


def collector_workload(env, num_envs: int) -> Callable[[], tuple[int, float]]:
    frames_per_batch = max(1024, 64 * num_envs)
    collector = Collector(
        env,
        policy=None,
        frames_per_batch=frames_per_batch,
        total_frames=-1,
        **IN_PROCESS_COLLECTOR_OPTIONS,
    )
    batches = iter(collector)
    return timed(lambda: sum(next(batches).numel() for _ in range(COLLECTOR_BATCHES)))


def box2d_workload(steps: int = 20_000) -> Callable[[], tuple[int, float]]:
    env = gym.make("LunarLander-v3")
    env.reset(seed=0)
    env.action_space.seed(0)

    def run() -> int:
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
        return steps

    return timed(run)


def measure(workloads: dict[str, Callable[[], tuple[int, float]]]) -> dict[str, float]:
    """Best frames/s of each workload over REPEATS rounds. Each round runs every workload once,
    so that the figures compared with each other meet the same machine load."""
    best = dict.fromkeys(workloads, 0.0)
    for run in workloads.values():  # warm-up
        run()
    for _ in range(REPEATS):
        for name, run in workloads.items():
            frames, seconds = run()
            best[name] = max(best[name], frames / seconds)
    return best


def random_episode_length(num_envs: int = 256, steps: int = 400) -> float:
    """Mean length (control steps) of random-policy episodes of the land task."""
    env = LanderEnv(num_envs, seed=1)
    data = env.rollout(steps, break_when_any_done=False)
    return num_envs * steps / max(int(data["next", "done"].sum()), 1)


def random_controls(batch: LanderBatch, steps: int, rng: np.random.Generator) -> np.ndarray:
    """Random-policy actuator controls, held over each frame skip: (N, steps * frame_skip, nu)."""
    actions = rng.integers(batch.task.num_actions, size=(batch.num_envs, steps))
    return np.repeat(batch.actuator_controls(actions), batch.physics.frame_skip, axis=1)


class RolloutEngine:
    """The stepping engine the env had before ``mujoco.batch``, for the ceiling (d) and the engine
    study: each lander's own MjModel (its terrain copied from the batch), a ``mujoco.rollout``
    pool with as many threads as the batch (the caller waits), one MjData per thread, and
    ``mjSTATE_FULLPHYSICS`` state vectors, which carry no solver warm start."""

    SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS

    def __init__(self, physics: lander_physics.LanderPhysics) -> None:
        self.physics = physics
        self.models = [physics.model_of(i) for i in range(physics.num_envs)]
        threads = physics.num_threads if physics.num_threads > 1 else 0
        self.pool = rollout.Rollout(nthread=threads)
        self.datas = [mujoco.MjData(physics.model) for _ in range(max(threads, 1))]
        self.nstate = mujoco.mj_stateSize(physics.model, self.SPEC)
        self._data = mujoco.MjData(physics.model)

    def initial_states(self) -> np.ndarray:
        """The batch's current states as state vectors, the models' terrains brought up to date."""
        physics, data = self.physics, self._data
        rows = physics.terrain_geoms
        states = np.empty((physics.num_envs, self.nstate))
        for i, model in enumerate(self.models):
            for name, values in physics.terrain_fields.items():
                getattr(model, name)[rows] = values[i]
            mujoco.mj_setState(model, data, physics.state[i], lander_physics.STATE_SPEC)
            mujoco.mj_getState(model, data, states[i], self.SPEC)
        return states

    def rollout(self, state: np.ndarray, controls: np.ndarray) -> np.ndarray:
        """One call: every lander ``T`` physics steps of ``controls`` (N, T, nu) from ``state``;
        returns the last states."""
        n, steps, _ = controls.shape
        states = np.empty((n, steps, self.nstate))
        sensors = np.empty((n, steps, self.physics.model.nsensordata))
        self.pool.rollout(
            self.models, self.datas, state, np.ascontiguousarray(controls),
            control_spec=mujoco.mjtState.mjSTATE_CTRL, skip_checks=True, nstep=steps,
            state=states, sensordata=sensors,
        )  # fmt: skip
        return states[:, -1]


def engine_workload(num_envs: int, engine: str, per_step: bool, rounds: int = 8, horizon: int = 16):
    """The physics alone: ``rounds`` times, all landers ``horizon`` control steps of random
    controls from the states of a running random-policy batch (so that flight and ground contact
    mix as in the env), through ``engine`` ("rollout": :class:`RolloutEngine`; "batch": the
    env's ``LanderPhysics``), one call per control step (``per_step``, as an env steps) or one
    call for all of them (open-loop: the ceiling). Returns (env steps, s) of the stepping only."""
    batch = LanderBatch(num_envs, seed=2)
    batch.reset()
    rng = np.random.default_rng(0)
    physics = batch.physics
    skip = physics.frame_skip
    stepper = RolloutEngine(physics) if engine == "rollout" else None

    def run() -> tuple[int, float]:
        elapsed = 0.0
        for _ in range(rounds):
            _random_steps(batch, rng, 25)  # untimed: move on to new states
            saved = physics.state.copy()
            controls = random_controls(batch, horizon, rng)
            state = stepper.initial_states() if stepper else None
            start = time.perf_counter()
            if stepper is None and per_step:
                for k in range(horizon):
                    physics.step(controls[:, k * skip])
            elif stepper is None:
                physics.rollout_open_loop(controls)
            elif per_step:
                for k in range(horizon):
                    state = stepper.rollout(state, controls[:, k * skip : (k + 1) * skip])
            else:
                stepper.rollout(state, controls)
            elapsed += time.perf_counter() - start
            physics.state[:] = saved
        return num_envs * horizon * rounds, elapsed

    return run


def _random_steps(batch: LanderBatch, rng: np.random.Generator, steps: int) -> None:
    for _ in range(steps):
        result = batch.step(rng.integers(batch.task.num_actions, size=batch.num_envs))
        done = result.terminated | result.truncated
        if done.any():
            batch.reset(np.flatnonzero(done))


# ---------------------------------------------------------------- design measurements
def heuristic_outcome(batch: LanderBatch) -> tuple[float, float]:
    observation = batch.reset()
    n = batch.num_envs
    done, returns, success = np.zeros(n, bool), np.zeros(n), np.zeros(n, bool)
    while not done.all():
        result = batch.step(heuristic_action(observation, "land"))
        returns += np.where(done, 0.0, result.reward)
        ending = ~done & (result.terminated | result.truncated)
        success |= ending & result.success
        done |= ending
        observation = result.observation
    return float(success.mean()), float(returns.mean())


def timestep_study(episode_steps: int) -> str:
    rows = []
    for dt in TIMESTEPS:
        success, mean_return = heuristic_outcome(
            LanderBatch(HEURISTIC_EPISODES, seed=0, timestep=dt)
        )
        single = LanderBatch(64, seed=3, num_threads=0, timestep=dt)
        controls = random_controls(single, episode_steps, np.random.default_rng(0))
        single.reset()
        start = time.perf_counter()
        single.physics.rollout_open_loop(controls)
        per_step = (time.perf_counter() - start) / (64 * episode_steps) * 1e6
        fall = lander_physics.LanderPhysics(1, 0.02, -10.0, timestep=dt)
        fall.set_state(np.array([0]), np.array([[0.0, 50.0, 0, 0, 0]]), np.zeros((1, 5)))
        for _ in range(50):  # 1 s
            fall.step(np.zeros((1, fall.nu)))
        fall_error = abs((50.0 - fall.qpos[0, 1]) / (10.0 / 2) - 1.0)
        rows.append(
            [f"{dt:g} s", fall.frame_skip, f"{success:.0%}", f"{mean_return:.1f}",
             f"{fall_error:.2%}", f"{per_step:.1f}"]
        )  # fmt: skip
    return markdown_table(
        ["timestep", "physics steps per 50 Hz step", "heuristic landed (100 seeds)",
         "mean return", "free-fall error at 1 s", "physics µs per env step (1 thread)"],
        rows,
    )  # fmt: skip


def terrain_variant(kind: str) -> mujoco.MjModel:
    """lander.xml with its terrain as static boxes (as shipped), mocap boxes or a heightfield."""
    spec = mujoco.MjSpec.from_file(str(lander_physics.MODEL_PATH))
    boxes = [spec.geom(f"terrain_{k}") for k in range(8)]
    if kind == "mocap boxes":
        for box in boxes:
            body = spec.worldbody.add_body(mocap=True, pos=box.pos)
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=box.size, contype=0, conaffinity=1)
            spec.delete(box)
    elif kind == "heightfield":
        for box in boxes:
            spec.delete(box)
        columns = 4 * (terrain.TERRAIN_VERTICES - 1) + 1
        half_height = terrain.TERRAIN_MAX_HEIGHT / 2
        spec.add_hfield(name="ground", nrow=2, ncol=columns, size=[10, 0.4, 2 * half_height, 0.1])
        # Flat at the pad's height; MuJoCo normalizes elevations to [0, 1], so the two end
        # columns carry the extremes (the floor and the top of the range).
        elevation = np.full((2, columns), 0.5)
        elevation[:, 0], elevation[:, -1] = 0.0, 1.0
        spec.hfield("ground").userdata = elevation.ravel().tolist()
        spec.worldbody.add_geom(
            type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="ground", pos=[0, 0, terrain.FLOOR_Z],
            contype=0, conaffinity=1,
        )  # fmt: skip
    return spec.compile()


def terrain_study(steps: int = 400, n: int = 64) -> str:
    pool = rollout.Rollout(nthread=0)
    rows = []
    for kind in ("static boxes (shipped)", "mocap boxes", "heightfield"):
        model = terrain_variant(kind)
        data = mujoco.MjData(model)
        spec = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_MOCAP_POS
        costs = []
        for x, z, gravity in ((0.0, 8.0, 0.0), (0.0, 0.47, -10.0), (6.0, 0.47, -10.0)):
            model.opt.gravity[2] = gravity
            mujoco.mj_resetData(model, data)
            data.qpos[:2] = x, z
            state = np.empty((n, mujoco.mj_stateSize(model, RolloutEngine.SPEC)))
            mujoco.mj_getState(model, data, state[0], RolloutEngine.SPEC)
            state[:] = state[0]
            control = np.zeros((n, steps, mujoco.mj_stateSize(model, spec)))
            control[:, :, model.nu :] = model.body_pos[model.body_mocapid >= 0].ravel()
            start = time.perf_counter()
            pool.rollout([model] * n, [data], state, control, control_spec=spec, nstep=steps)
            costs.append((time.perf_counter() - start) / (n * steps) * 1e6)
        rows.append([kind, *(f"{c:.2f}" for c in costs)])
    return markdown_table(
        ["terrain", "µs/physics step in flight", "standing on the pad", "standing on terrain"], rows
    )


def threads_study() -> str:
    rows = []
    for n in (1, 4, 8, 16, 32, 64):
        rates = []
        for threads in (0, os.cpu_count() or 1):
            batch = LanderBatch(n, seed=0, num_threads=threads)
            batch.reset()
            actions = np.random.default_rng(0).integers(4, size=(2000, n))
            rates.append(best_rate(lambda b=batch, a=actions: _numpy_loop(b, a)))
        rows.append([n, f"{rates[0] / 1e3:.1f}k", f"{rates[1] / 1e3:.1f}k"])
    return markdown_table(
        ["N", "calling thread", f"{os.cpu_count()} threads (the caller and the pool's)"], rows
    )


def engine_study() -> str:
    """Physics steps/s (as env steps) of both engines, per control step and open-loop."""
    variants = [(engine, per_step) for engine in ("rollout", "batch") for per_step in (True, False)]
    rows = []
    for n in ENGINE_STUDY_ENVS:
        rate = measure({v: engine_workload(n, *v) for v in variants})
        threads = lander_physics.default_num_threads(n)
        label = f"{n} ({threads} threads)" if threads > 1 else f"{n} (calling thread)"
        cells = [k(rate[v]) for v in variants]
        gain = rate[("batch", True)] / rate[("rollout", True)]
        rows.append([label, *cells, f"{gain:.2f}x"])
    return markdown_table(
        ["N", "mujoco.rollout, per control step", "mujoco.rollout, open-loop (d)",
         "mujoco.batch, per control step (shipped)", "mujoco.batch, open-loop (d')",
         "per control step: batch / rollout"],
        rows,
    )  # fmt: skip


def bounds_study(steps: int = 1000) -> str:
    """LanderBatch steps/s (random policy, land task) with the terrain boxes' own bounding
    volumes (shipped) against bounds that hold any terrain, and whether both give the same
    observations."""
    rows, same = [], True
    for n, threads in ((64, 0), (256, os.cpu_count() or 1)):
        workloads, observations = {}, {}
        for tight in (False, True):
            batch = LanderBatch(n, seed=0, num_threads=threads)
            batch.physics.tight_bounds = tight
            batch.reset()
            actions = np.random.default_rng(0).integers(4, size=(steps, n))
            observations[tight] = [batch.step(a).observation.copy() for a in actions[:200]]
            workloads[tight] = timed(lambda b=batch, a=actions: _numpy_loop(b, a))
        same &= all(np.array_equal(a, b) for a, b in zip(*observations.values()))
        rate = measure(workloads)
        label = f"{n} ({threads} threads)" if threads > 1 else f"{n} (calling thread)"
        rows.append([label, k(rate[False]), k(rate[True]), f"{rate[True] / rate[False]:.2f}x"])
    table = markdown_table(["N", "loose bounds", "own bounds (shipped)", "ratio"], rows)
    verdict_line = "identical" if same else "DIFFERENT"
    return f"{table}\n\nObservations over the first 200 steps with either bounds: {verdict_line}."


def _numpy_loop(batch: LanderBatch, actions: np.ndarray) -> int:
    for action in actions:
        result = batch.step(action)
        done = result.terminated | result.truncated
        if done.any():
            batch.reset(np.flatnonzero(done))
    return actions.size


def k(rate: float) -> str:
    return f"{rate / 1e3:.1f}k"


def verdict(value: float, goal: float) -> str:
    return f"{value:.2f} (goal >= {goal:g}: {'met' if value >= goal else 'NOT met'})"


def speed_tables(lander: dict, box2d: float, gymenv: tuple[float, float]) -> str:
    """``lander``: N (or (N, "full")) -> (rollout, Collector, ceiling (d), ceiling (d'))."""
    header = ["env", "rollout", "Collector", "ceiling (d)", "ceiling (d')", "rollout / (d)"]
    header += ["Collector / (d)", "rollout / (d')", "rollout / Box2D"]
    rows = []
    for n, (r, c, cap, batch_cap) in lander.items():
        label = f"LanderEnv N={n}" if isinstance(n, int) else f"LanderEnv N={n[0]}, components"
        rows.append(
            [label, k(r), k(c), k(cap), k(batch_cap), f"{r / cap:.0%}", f"{c / cap:.0%}"]
            + [f"{r / batch_cap:.0%}", f"{r / box2d:.2f}x"]
        )
    rows.append(["Gymnasium LunarLander-v3, Python loop", k(box2d), *[""] * 6, "1.00x"])
    rows.append(
        ["TorchRL GymEnv(LunarLander-v3)", k(gymenv[0]), k(gymenv[1]), *[""] * 5]
        + [f"{gymenv[0] / box2d:.2f}x"]
    )
    (r256, c256, cap, batch_cap), (r1, c1, *_) = lander[256], lander[1]
    goals = [
        [
            "N=256 / ceiling (d)",
            verdict(r256 / cap, GOAL_CEILING),
            verdict(c256 / cap, GOAL_CEILING),
        ],
        [
            "N=256 / ceiling (d'), not the issue's (d)",
            verdict(r256 / batch_cap, GOAL_CEILING),
            verdict(c256 / batch_cap, GOAL_CEILING),
        ],
        [
            "N=256 / Box2D loop",
            verdict(r256 / box2d, GOAL_BOX2D),
            verdict(c256 / box2d, GOAL_BOX2D),
        ],
        [
            "N=1 / TorchRL GymEnv",
            verdict(r1 / gymenv[0], GOAL_GYMENV),
            verdict(c1 / gymenv[1], GOAL_GYMENV),
        ],
    ]
    bound = (
        f"The two N=256 goals together: {GOAL_BOX2D:g}x the Box2D loop is "
        f"{k(GOAL_BOX2D * box2d)} steps/s, {GOAL_BOX2D * box2d / cap:.0%} of this run's ceiling "
        f"(d) and {GOAL_BOX2D * box2d / batch_cap:.0%} of (d')."
    )
    return "\n\n".join(
        [
            markdown_table(header, rows),
            markdown_table(["goal", "rollout", "Collector"], goals),
            bound,
        ]
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0]
        + " Writes its section of bench/results.md (about 10 minutes on 2 cores; run it alone).",
    )
    parser.add_argument(
        "--no-write", action="store_true", help="print the section, leave results.md as it is"
    )
    args = parser.parse_args()
    torch.set_num_threads(1)
    load_start = os.getloadavg()[0]
    episode_steps = round(random_episode_length())
    workloads = {}
    for n in BATCH_SIZES:
        workloads[f"rollout {n}"] = rollout_workload(LanderEnv(n, seed=0), ROLLOUT_FRAMES[n])
        workloads[f"collector {n}"] = collector_workload(LanderEnv(n, seed=0), n)
        workloads[f"ceiling {n}"] = engine_workload(n, "rollout", per_step=False)
        workloads[f"batch ceiling {n}"] = engine_workload(n, "batch", per_step=False)
    for n in (1, 256):  # with the optional nested reward components
        full = LanderEnv(n, seed=0, reward_components=True)
        workloads[f"rollout {n} full"] = rollout_workload(full, ROLLOUT_FRAMES[n])
        full = LanderEnv(n, seed=0, reward_components=True)
        workloads[f"collector {n} full"] = collector_workload(full, n)
    workloads["box2d"] = box2d_workload()
    workloads["gymenv rollout"] = rollout_workload(GymEnv("LunarLander-v3"), ROLLOUT_FRAMES[1])
    workloads["gymenv collector"] = collector_workload(GymEnv("LunarLander-v3"), 1)
    rate = measure(workloads)
    load_end = os.getloadavg()[0]
    lander = {
        n: tuple(
            rate[f"{kind} {n}"] for kind in ("rollout", "collector", "ceiling", "batch ceiling")
        )
        for n in BATCH_SIZES
    }
    for n in (1, 256):
        lander[(n, "full")] = (
            rate[f"rollout {n} full"],
            rate[f"collector {n} full"],
            *lander[n][2:],
        )
    box2d, gymenv = rate["box2d"], (rate["gymenv rollout"], rate["gymenv collector"])
    body = "\n\n".join(
        [
            f"Random-policy env steps per second (best of {REPEATS} rounds; each round runs every "
            "workload once, so that compared figures meet the same load), land task, discrete "
            "actions, "
            f"`torch.set_num_threads(1)`. Load average {load_start:.2f} before and "
            f"{load_end:.2f} after these figures (2 cores: above about 0.5, something else ran).",
            speed_tables(lander, box2d, gymenv),
            "Ceiling (d), the issue's: one `mujoco.rollout` call per round steps all landers 16 "
            "control steps (32 physics steps) of random controls, open-loop, each on its own "
            "model (its terrain) with one MjData per thread, on a pool of as many threads as the "
            "env's, from the states of a running random-policy batch, so that flight and ground "
            "contact mix as in the env; env steps = physics steps / frame skip (2). Ceiling (d'): "
            "the same steps as one `mujoco.batch` call (`LanderPhysics.rollout_open_loop`), the "
            "engine the env steps with, whose caller thread works too and whose solver keeps its "
            'warm start (see "Stepping engine" below). "components": '
            "`reward_components=True`. Random-policy episodes last "
            f"{episode_steps} steps on average.",
            "### Stepping engine (the physics alone, steps/s)",
            "The env first stepped with `mujoco.rollout`, one call per control step, like the "
            "issue's sketch. A rollout call starts every trajectory from a state vector that "
            "cannot carry the constraint solver's warm start, so each control step's solve "
            "started cold, and the calling thread slept while the pool worked. "
            "`mujoco.batch.Batch` (MuJoCo 4.0, which rlpipe pins) keeps each lander's whole "
            "integration state, warm start included, as a row, and the caller is one of its "
            "threads: each lander steps "
            "exactly as one MjData stepped on and on. Same workload as the ceilings (16 random "
            "control steps per round from running states); per control step = one call per "
            "control step, as the env does.",
            engine_study(),
            "### Timestep (why 0.01 s, 2 physics steps per control step)",
            timestep_study(episode_steps),
            "### Terrain representation (one thread, 64 landers)",
            terrain_study(),
            "### Terrain bounding volumes (LanderBatch, numpy loop, steps/s)",
            "Each terrain box's AABB and bounding sphere are its own size, set at every reset, "
            "instead of bounds that hold any segment (3.5 units of half length; in 2,000 random "
            "grounds the median is 1.04 and the longest 1.47): MuJoCo's broadphase then passes "
            "fewer lander-terrain pairs to the narrowphase. The contacts stay the same: the "
            "pairs it skips are those whose exact bounds do not overlap, which cannot touch.",
            bounds_study(),
            "### Threads for small batches (LanderBatch, numpy loop, steps/s)",
            threads_study(),
        ]
    )
    print(body)
    if not args.no_write:
        write_section("lander_env", body, command=COMMAND)


if __name__ == "__main__":
    main()
