"""Benchmark of the MuJoCo walker: random-policy env steps per second and what the rlpipe side
needs to know (``.venv/bin/python -m bench.bench_walker_env``; prints, writes nothing).

(a) ``WalkerEnv`` (TorchRL rollout, uniformly random actions) and the numpy ``WalkerBatch`` under
    it, at N = 1 and N = 64; (b) the physics alone (one ``WalkerPhysics.step`` per action);
(c) the lecture's gait and the gait policy iteration finds on the estimated 16-state model:
    speed, return per episode, episode length under random actions. Best of a few repeats (the
    machine is shared: the load average is printed).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import numpy as np

import rlpipe  # noqa: F401  (MUJOCO_GL, Gymnasium ids)
from rlpipe.envs import WalkerEnv
from rlpipe.envs.walker.abstraction import decode_targets, estimate_finite_mdp, gait_cycle
from rlpipe.envs.walker.core import WalkerBatch
from rlpipe.tabular import policy_iteration

BATCH_SIZES = (1, 64)
REPEATS = 3
FRAMES = {1: 1000, 64: 12_800}
LECTURE_GAIT = [1, 2, 3, 7, 4, 8, 12, 13]
TOGGLES = (1, 3, 4, 12)
GAMMA = 0.9


def best_rate(run: Callable[[], int]) -> float:
    """Best frames/s of ``run`` (which returns its frame count) over REPEATS, after a warm-up."""
    run()
    best = 0.0
    for _ in range(REPEATS):
        start = time.perf_counter()
        frames = run()
        best = max(best, frames / (time.perf_counter() - start))
    return best


def env_rate(n: int, continuous: bool = False) -> float:
    env = WalkerEnv(n, continuous, seed=0)
    steps = FRAMES[n] // n
    return best_rate(lambda: env.rollout(steps, break_when_any_done=False).numel())


def batch_rate(n: int) -> float:
    batch = WalkerBatch(n, seed=0)
    rng = np.random.default_rng(0)
    steps = FRAMES[n] // n

    def run() -> int:
        batch.reset()
        for _ in range(steps):
            result = batch.step(rng.integers(4, size=n))
            done = result.terminated | result.truncated
            if done.any():
                batch.reset(np.flatnonzero(done))
        return steps * n

    return best_rate(run)


def physics_rate(n: int) -> float:
    batch = WalkerBatch(n, seed=0)
    batch.reset()
    ctrl = decode_targets(np.zeros((n, 4)))  # all targets mid-way: standing, no falls
    steps = FRAMES[n] // n

    def run() -> int:
        for _ in range(steps):
            batch.physics.step(ctrl)
        return steps * n

    return best_rate(run)


def follow(cycle: list[int], n: int = 16, steps: int = 100) -> tuple[float, float, int]:
    """Speed (m/s), return per 100-step episode and falls of ``n`` walkers walking ``cycle``."""
    batch = WalkerBatch(n, seed=1, start_state=cycle[-1])
    batch.reset()
    start, total, falls = batch.torso_x, np.zeros(n), 0
    for t in range(steps):
        action = np.array([TOGGLES.index(s ^ cycle[t % len(cycle)]) for s in batch.state])
        result = batch.step(action)
        total += result.reward
        falls += int(result.terminated.sum())
    speed = (batch.torso_x - start).mean() / (steps * batch.physics.control_dt)
    return float(speed), float(total.mean()), falls


def random_episode_length(n: int = 64, steps: int = 300) -> float:
    env = WalkerEnv(n, seed=2)
    td = env.rollout(steps, break_when_any_done=False)
    return float(n * steps / max(int(td["next", "done"].sum()), 1))


def main() -> None:
    print(f"load average before: {os.getloadavg()}, cores: {os.cpu_count()}")
    for n in BATCH_SIZES:
        print(
            f"N={n:3d}: WalkerEnv rollout {env_rate(n):8.0f} steps/s, continuous "
            f"{env_rate(n, True):8.0f}, WalkerBatch {batch_rate(n):8.0f}, physics alone "
            f"{physics_rate(n):8.0f} (x50 physics steps)"
        )
    print(f"load average after: {os.getloadavg()}")
    mdp = estimate_finite_mdp(WalkerEnv(64, seed=3), steps=200, seed=0)
    policy = policy_iteration(mdp, GAMMA).policy
    prefix, cycle = gait_cycle(mdp, policy, 0)
    print(f"policy iteration (gamma {GAMMA}) on the estimated model: {prefix} then {cycle}")
    for name, gait in (("lecture", LECTURE_GAIT), ("estimated model's", cycle)):
        speed, ret, falls = follow(gait)
        print(f"{name} gait: {speed:.3f} m/s, return {ret:.1f} per 100 actions, falls {falls}")
    print(f"random actions: mean episode length {random_episode_length():.1f} actions")


if __name__ == "__main__":
    main()
