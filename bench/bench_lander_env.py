"""Benchmark of the MuJoCo lander: random-policy env steps per second, and the design measurements.

All in one run (``.venv/bin/python -m bench.bench_lander_env``), written to bench/results.md:

(a) ``LanderEnv`` with N = 1, 16, 256 through a TorchRL rollout and through a ``Collector``;
(b) Gymnasium's LunarLander-v3 (Box2D) in a plain Python loop;
(c) TorchRL's ``GymEnv("LunarLander-v3")``, rollout and Collector;
(d) the ceiling: the same MJCF, models and threads stepped open-loop by ``mujoco.rollout`` in one
    call per episode-length of random controls, converted to env steps (physics steps / frame skip);

and the measurements behind the design: the timestep (heuristic outcomes, free-fall error and cost
per timestep), the terrain representation (boxes, mocap boxes, heightfield), the thread count
for small batches and the pool's chunk size. Every figure is the best of a few repeats (the
machine is shared).
"""

from __future__ import annotations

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
from rlpipe.components import IN_PROCESS_COLLECTOR_OPTIONS
from rlpipe.envs import LanderEnv
from rlpipe.envs.lander import physics as lander_physics
from rlpipe.envs.lander import terrain
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.heuristic import heuristic_action

COMMAND = ".venv/bin/python -m bench.bench_lander_env"
BATCH_SIZES = (1, 16, 256)
REPEATS = 5
ROLLOUT_FRAMES = {1: 4000, 16: 16_000, 256: 51_200}
COLLECTOR_BATCHES = 4
TIMESTEPS = (0.01, 0.005, 0.0025, 0.001)  # the last is the reference
HEURISTIC_EPISODES = 100
GOAL_CEILING, GOAL_BOX2D, GOAL_GYMENV = 0.60, 4.0, 1.0
CHUNK_STUDY_ENVS = 256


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


def ceiling_workload(
    num_envs: int,
    rounds: int = 8,
    horizon: int = 16,
    between: int = 25,
    chunk_size: int | None = None,
):
    """The physics alone: the same models and threads stepped open-loop by one ``mujoco.rollout``
    call per round, ``horizon`` control steps of random controls, from the states of a running
    random-policy batch (so that flight and contact mix as in the env); returns (env steps, s).
    ``chunk_size``: landers per pool task (None: MuJoCo's default)."""
    batch = LanderBatch(num_envs, seed=2)
    batch.reset()
    rng = np.random.default_rng(0)
    physics = batch.physics

    def run() -> tuple[int, float]:
        elapsed = 0.0
        for _ in range(rounds):
            _random_steps(batch, rng, between)  # untimed: move on to new states
            saved = physics.state.copy()
            controls = random_controls(batch, horizon, rng)
            start = time.perf_counter()
            physics.rollout_open_loop(controls, chunk_size)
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
            state = np.empty((n, mujoco.mj_stateSize(model, lander_physics.STATE_SPEC)))
            mujoco.mj_getState(model, data, state[0], lander_physics.STATE_SPEC)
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
    return markdown_table(["N", "calling thread", f"{os.cpu_count()} pool threads"], rows)


def chunk_study(num_envs: int = 256) -> str:
    """Env rollout and ceiling steps/s for several pool chunk sizes (landers per pool task)."""
    threads = lander_physics.default_num_threads(num_envs)
    mujoco_default = max(1, num_envs // (10 * threads))  # what the env ships (chunk_size None)
    sizes = sorted({mujoco_default, 2 * mujoco_default, num_envs // (2 * threads)})
    sizes.append(num_envs // threads)
    workloads = {}
    for size in sizes:
        env = LanderEnv(num_envs, seed=0)
        env.batch.physics.chunk_size = size
        workloads[("rollout", size)] = rollout_workload(env, ROLLOUT_FRAMES[num_envs])
        workloads[("ceiling", size)] = ceiling_workload(num_envs, chunk_size=size)
    rate = measure(workloads)
    rows = []
    for size in sizes:
        label = f"{size} (MuJoCo's default, shipped)" if size == mujoco_default else str(size)
        rows.append([label, k(rate[("rollout", size)]), k(rate[("ceiling", size)])])
    return markdown_table(
        ["landers per pool task", "env rollout (per-step calls)", "ceiling (one call per round)"],
        rows,
    )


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
        label = f"{n} ({threads} pool threads)" if threads else f"{n} (calling thread)"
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
    header = ["env", "rollout", "Collector", "ceiling (d)", "rollout / ceiling"]
    header += ["Collector / ceiling", "rollout / Box2D"]
    rows = [
        [f"LanderEnv N={n}", k(r), k(c), k(cap), f"{r / cap:.0%}", f"{c / cap:.0%}"]
        + [f"{r / box2d:.2f}x"]
        for n, (r, c, cap) in lander.items()
        if isinstance(n, int)
    ]
    rows += [
        [f"LanderEnv N={n[0]}, reward_components=True", k(r), k(c), k(cap)]
        + [f"{r / cap:.0%}", f"{c / cap:.0%}", f"{r / box2d:.2f}x"]
        for n, (r, c, cap) in lander.items()
        if not isinstance(n, int)
    ]
    rows.append(["Gymnasium LunarLander-v3, Python loop", k(box2d), "", "", "", "", "1.00x"])
    rows.append(
        ["TorchRL GymEnv(LunarLander-v3)", k(gymenv[0]), k(gymenv[1]), "", "", ""]
        + [f"{gymenv[0] / box2d:.2f}x"]
    )
    (r256, c256, cap), (r1, c1, _) = lander[256], lander[1]
    goals = [
        ["N=256 / ceiling", verdict(r256 / cap, GOAL_CEILING), verdict(c256 / cap, GOAL_CEILING)],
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
        f"(the physics alone, stepped without returning to Python between control steps)."
    )
    return "\n\n".join(
        [
            markdown_table(header, rows),
            markdown_table(["goal", "rollout", "Collector"], goals),
            bound,
        ]
    )


def main() -> None:
    torch.set_num_threads(1)
    load_start = os.getloadavg()[0]
    episode_steps = round(random_episode_length())
    workloads = {}
    for n in BATCH_SIZES:
        workloads[f"rollout {n}"] = rollout_workload(LanderEnv(n, seed=0), ROLLOUT_FRAMES[n])
        workloads[f"collector {n}"] = collector_workload(LanderEnv(n, seed=0), n)
        workloads[f"ceiling {n}"] = ceiling_workload(n)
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
        n: (rate[f"rollout {n}"], rate[f"collector {n}"], rate[f"ceiling {n}"]) for n in BATCH_SIZES
    }
    for n in (1, 256):
        lander[(n, "full")] = (rate[f"rollout {n} full"], rate[f"collector {n} full"], lander[n][2])
    box2d, gymenv = rate["box2d"], (rate["gymenv rollout"], rate["gymenv collector"])
    body = "\n\n".join(
        [
            f"Random-policy env steps per second (best of {REPEATS} rounds; each round runs every "
            "workload once, so that compared figures meet the same load), land task, discrete "
            "actions, "
            f"`torch.set_num_threads(1)`. Load average {load_start:.2f} before and "
            f"{load_end:.2f} after these figures (2 cores: above about 0.5, something else ran).",
            speed_tables(lander, box2d, gymenv),
            "Ceiling (d): `LanderPhysics.rollout_open_loop`, the same models and thread pool; one "
            "`mujoco.rollout` call per round steps all landers 16 control steps (32 physics "
            "steps) of random controls, open-loop, from the states of a running random-policy "
            "batch, so that flight and ground contact mix as in the env; env steps = physics "
            f"steps / frame skip (2). Random-policy episodes last {episode_steps} steps on "
            "average.",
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
            f"### Pool chunks ({CHUNK_STUDY_ENVS} landers, "
            f"{lander_physics.default_num_threads(CHUNK_STUDY_ENVS)} threads, steps/s)",
            "One `mujoco.rollout` call per control step hands the pool N / chunk tasks; the "
            "ceiling's one call per 16 control steps pays that hand-off 16 times less often. "
            "Rerun to rerun the fastest size changes (two runs on 2026-12-13: 12 in one, 64 "
            "in the other, each by 10 to 13 %), so the env keeps MuJoCo's default.",
            chunk_study(CHUNK_STUDY_ENVS),
        ]
    )
    print(body)
    write_section("lander_env", body, command=COMMAND)


if __name__ == "__main__":
    main()
