"""Soak of the MuJoCo lander: many steps of random and extreme actions, counting what goes wrong.

``.venv/bin/python -m bench.soak [--steps N] [--envs K]`` steps ``LanderEnv`` batches of K landers
(TorchRL ``step_and_maybe_reset``, finished landers reset alone) for N lander steps in total,
split evenly over four phases: the land task with uniformly random discrete actions, land with
extreme continuous throttles (corners and edges of [-1, 1]^2), and the paper's two tasks with
random discrete actions. It counts non-finite observations, rewards and physics states,
observations outside the Gymnasium bounds, MuJoCo warnings (every ``MjData.warning`` counter, and
MuJoCo's user-warning hook, which otherwise prints and writes MUJOCO_LOG.TXT) and Python warnings,
and samples the process's resident memory. Writes its section of bench/results.md.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import mujoco
import numpy as np
import torch

import rlpipe  # noqa: F401  (MUJOCO_GL)
from bench.common import markdown_table, write_section
from rlpipe.envs import LanderEnv

COMMAND = ".venv/bin/python -m bench.soak"
PHASES = (  # (name, task, continuous)
    ("land, random discrete", "land", False),
    ("land, extreme continuous", "land", True),
    ("direct_landing, random discrete", "direct_landing", False),
    ("stable_control, random discrete", "stable_control", False),
)
MEMORY_SAMPLES = 10
EXTREME_LEVELS = np.array([-1.0, 0.0, 1.0], dtype=np.float32)


def rss_mib() -> float:
    """Resident memory of this process in MiB (Linux /proc)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def actions(env: LanderEnv, rng: np.random.Generator) -> torch.Tensor:
    """Uniform random discrete actions, or extreme throttles: each entry -1, 0 or +1."""
    n = env.batch_size[0]
    if env.continuous:
        return torch.from_numpy(rng.choice(EXTREME_LEVELS, size=(n, 2)))
    return torch.from_numpy(rng.integers(0, env.batch.task.num_actions, size=n))


def soak_phase(
    name: str, task: str, continuous: bool, steps: int, envs: int, seed: int, memory: list
) -> dict:
    """Step one env for ``steps`` lander steps; append (steps so far, RSS) samples to memory."""
    env = LanderEnv(envs, task=task, continuous=continuous, seed=seed)
    bound = torch.from_numpy(env.batch.task.observation_bounds())
    rng = np.random.default_rng(seed)
    td = env.reset()
    memory.append(rss_mib())  # the env built: from here, stepping only
    counts = {"nonfinite": 0, "out_of_bounds": 0, "episodes": 0}
    calls = max(steps // envs, 1)
    sample_every = max(calls // MEMORY_SAMPLES, 1)
    start = time.perf_counter()
    for call in range(calls):
        td["action"] = actions(env, rng)
        out, td = env.step_and_maybe_reset(td)
        nxt = out["next"]
        observation, reward = nxt["observation"], nxt["reward"]
        counts["nonfinite"] += int((~torch.isfinite(observation)).sum())
        counts["nonfinite"] += int((~torch.isfinite(reward)).sum())
        counts["out_of_bounds"] += int((observation.abs() > bound).any(-1).sum())
        counts["episodes"] += int(nxt["done"].sum())
        if (call + 1) % sample_every == 0:
            memory.append(rss_mib())
    seconds = time.perf_counter() - start
    counts["nonfinite"] += int((~np.isfinite(env.batch.physics.state)).sum())
    result = {
        "phase": name,
        "steps": calls * envs,
        "seconds": seconds,
        "mujoco_warnings": env.batch.physics.warnings,
        **counts,
    }
    env.close()
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=10_000_000, help="lander steps in total")
    parser.add_argument("--envs", type=int, default=1024, help="landers per batch")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-write", action="store_true", help="print, leave results.md alone")
    args = parser.parse_args()
    torch.set_num_threads(1)
    hooked: list[str] = []
    previous_hook = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(hooked.append)
    per_phase = args.steps // len(PHASES)
    # Warm-up (models, thread pool, allocator) before the first memory figure.
    soak_phase("warm-up", "land", False, 32 * args.envs, args.envs, args.seed, [])
    start_rss = rss_mib()
    results, memory = [], {}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for k, (name, task, continuous) in enumerate(PHASES):
            memory[name] = []
            result = soak_phase(
                name, task, continuous, per_phase, args.envs, args.seed + k, memory[name]
            )
            results.append(result)
            print(result, f"rss {memory[name][-1]:.0f} MiB", flush=True)
    mujoco.set_mju_user_warning(previous_hook)
    total = {key: sum(r[key] for r in results) for key in results[0] if key != "phase"}
    rows = [
        [
            r["phase"],
            f"{r['steps']:,}",
            f"{r['episodes']:,}",
            f"{r['seconds']:.0f}",
            f"{r['steps'] / r['seconds'] / 1e3:.1f}k",
            r["nonfinite"],
            r["out_of_bounds"],
            r["mujoco_warnings"],
        ]
        for r in [*results, {"phase": "total", **total}]
    ]
    header = [
        "phase",
        "lander steps",
        "episodes",
        "s",
        "steps/s",
        "non-finite values",
        "obs outside bounds",
        "MuJoCo warnings",
    ]
    end_rss = rss_mib()
    body = "\n\n".join(
        [
            f"{total['steps']:,} lander steps in batches of {args.envs} landers (`LanderEnv`, "
            "TorchRL `step_and_maybe_reset`, finished landers reset alone), "
            f"{len(PHASES)} phases of {per_phase:,} steps, each on a fresh env. Extreme "
            "continuous actions: each throttle -1, 0 or +1. Non-finite values: entries of "
            "observations, rewards and the final physics states; bounds: the Gymnasium "
            "observation bounds of each task.",
            markdown_table(header, rows),
            f"Resident memory after warm-up {start_rss:.0f} MiB, at the end {end_rss:.0f} MiB. "
            f"Within each phase (one env stepped throughout; RSS once the env is built, then "
            f"{MEMORY_SAMPLES} samples while it steps):",
            markdown_table(
                ["phase", "RSS at start (MiB)", "min", "max", "at end", "end - start"],
                [
                    [
                        name,
                        f"{m[0]:.0f}",
                        f"{min(m):.0f}",
                        f"{max(m):.0f}",
                        f"{m[-1]:.0f}",
                        f"{m[-1] - m[0]:+.0f}",
                    ]
                    for name, m in memory.items()
                ],
            ),
            f"MuJoCo user warnings hooked: {len(hooked)}; Python warnings: {len(caught)}.",
        ]
    )
    print(body)
    if not args.no_write:
        write_section("soak", body, command=f"{COMMAND} --steps {args.steps} --envs {args.envs}")


if __name__ == "__main__":
    main()
