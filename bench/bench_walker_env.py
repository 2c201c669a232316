"""Benchmark of the MuJoCo walker: random-policy env steps per second and what the rlpipe side
needs to know (``.venv/bin/python -m bench.bench_walker_env``; writes its results.md section).

(a) ``WalkerEnv`` (TorchRL rollout, uniformly random actions) and the numpy ``WalkerBatch`` under
    it, at N = 1 and N = 64; (b) the physics alone (one ``WalkerPhysics.step`` per action);
(c) the lecture's gait and the gait policy iteration finds on the estimated 16-state model:
    speed, return per episode, episode length under random actions. Best of a few repeats (the
    machine is shared: the load average is printed).
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

import numpy as np

import rlpipe  # noqa: F401  (MUJOCO_GL, Gymnasium ids)
from bench.common import markdown_table, write_section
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
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--no-write", action="store_true", help="print the section, leave results.md as it is"
    )
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    rows = []
    for n in BATCH_SIZES:
        rows.append(
            [n, f"{env_rate(n):,.0f}", f"{env_rate(n, True):,.0f}", f"{batch_rate(n):,.0f}",
             f"{physics_rate(n):,.0f}"]
        )  # fmt: skip
    load_after = os.getloadavg()[0]
    mdp = estimate_finite_mdp(WalkerEnv(64, seed=3), steps=200, seed=0)
    policy = policy_iteration(mdp, GAMMA).policy
    prefix, cycle = gait_cycle(mdp, policy, 0)
    gaits = []
    for name, gait in (("the lecture's", LECTURE_GAIT), ("the estimated model's", cycle)):
        speed, ret, falls = follow(gait)
        gaits.append([name, " ".join(map(str, gait)), f"{speed:.3f}", f"{ret:.1f}", falls])
    body = "\n\n".join(
        [
            f"Random-policy steps per second (best of {REPEATS}; one step = one action, "
            f"{mdp.n_states} abstract states). Load average {load_before:.2f} before and "
            f"{load_after:.2f} after (2 cores).",
            markdown_table(
                ["N", "WalkerEnv rollout", "continuous", "WalkerBatch (numpy)", "physics alone"],
                rows,
            ),
            f"Policy iteration (gamma {GAMMA}) on the 16-state model estimated from random "
            f"actions: from state 0 {prefix} then the cycle {cycle}.",
            markdown_table(
                ["gait", "states", "torso speed (m/s)", "return per 100 actions", "falls"], gaits
            ),
            f"Random actions: mean episode length {random_episode_length():.1f} actions.",
        ]
    )
    print(body)
    if not args.no_write:
        write_section("walker_env", body, command=".venv/bin/python -m bench.bench_walker_env")


if __name__ == "__main__":
    main()
