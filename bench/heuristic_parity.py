"""Gymnasium's own heuristic on Gymnasium's Box2D lander and on rlpipe's MuJoCo one.

``.venv/bin/python -m bench.heuristic_parity [--seeds N] [--first-seed S]`` flies
``gymnasium.envs.box2d.lunar_lander.heuristic``, unmodified, on ``LunarLander-v3`` and on
``rlpipe/Lander-v0`` (and both continuous versions), one episode per seed S .. S+N-1 each, and
writes its section of bench/results.md: mean return with a bootstrap 95 % interval, the share of
episodes scoring >= 200 and the landed share with Wilson 95 % intervals, how episodes end, and
the mean episode length; then the goals (mean within 10 % of Box2D's, share >= 200 within 10
points of it).

The two simulators draw their episodes (terrain, start push, engine dispersion) from unrelated
generators, so seed s is not the same episode on both: the comparison is between two samples of
N episodes, and the differences carry their own (unpaired bootstrap) intervals. "Landed" is
rlpipe's success, applied to both: at rest with both feet (each leg's lowest corner) between the
flags.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from gymnasium.envs.box2d.lunar_lander import heuristic

import rlpipe  # noqa: F401  (registers rlpipe/Lander-v0)
from bench.common import markdown_table, write_section

COMMAND = ".venv/bin/python -m bench.heuristic_parity"
DEFAULT_SEEDS = 1000
SOLVED = 200.0  # Gymnasium's "solved" episode return
GOAL_MEAN_RATIO, GOAL_SHARE_POINTS = 0.10, 0.10
BOOTSTRAP_RESAMPLES = 10_000
Z95 = 1.959964
ENVS = {  # label -> (Gymnasium id, kwargs)
    "Box2D LunarLander-v3": ("LunarLander-v3", {}),
    "rlpipe/Lander-v0": ("rlpipe/Lander-v0", {}),
    "Box2D LunarLander-v3, continuous": ("LunarLander-v3", {"continuous": True}),
    "rlpipe/LanderContinuous-v0": ("rlpipe/LanderContinuous-v0", {}),
}
PAIRS = (("discrete", 0, 1), ("continuous", 2, 3))  # (name, Box2D row, rlpipe row)
ENDS = ("rest", "crash", "out", "time limit")


@dataclass
class Episodes:
    returns: np.ndarray
    lengths: np.ndarray
    landed: np.ndarray
    ends: list[str]
    seconds: float


def box2d_end(env: gym.Env, observation: np.ndarray, truncated: bool) -> tuple[str, bool]:
    """How a Box2D episode ended, and whether it landed (rlpipe's test on Box2D's bodies)."""
    lander = env.unwrapped
    if truncated:
        return "time limit", False
    if lander.game_over:
        return "crash", False
    if abs(observation[0]) >= 1.0:
        return "out", False
    feet = [
        min(leg.fixtures[0].shape.vertices, key=lambda v: (leg.transform * v)[1])
        for leg in lander.legs
    ]
    feet_x = [(leg.transform * vertex)[0] for leg, vertex in zip(lander.legs, feet)]
    return "rest", all(lander.helipad_x1 <= x <= lander.helipad_x2 for x in feet_x)


def rlpipe_end(info: dict, truncated: bool) -> tuple[str, bool]:
    components = info["reward_components"]
    if truncated:
        return "time limit", False
    if components["crash"]:
        return "crash", False
    if components["out_of_scene"]:
        return "out", False
    return "rest", bool(info["success"])


def fly(gym_id: str, kwargs: dict, seeds: range) -> Episodes:
    """One episode of Gymnasium's heuristic per seed."""
    env = gym.make(gym_id, **kwargs)
    returns, lengths, landed, ends = [], [], [], []
    start = time.perf_counter()
    for seed in seeds:
        observation, _ = env.reset(seed=seed)
        total, steps, terminated, truncated, info = 0.0, 0, False, False, {}
        while not (terminated or truncated):
            action = heuristic(env, observation)
            observation, reward, terminated, truncated, info = env.step(action)
            total += reward
            steps += 1
        if gym_id.startswith("rlpipe/"):
            end, success = rlpipe_end(info, truncated)
        else:
            end, success = box2d_end(env, observation, truncated)
        returns.append(total)
        lengths.append(steps)
        landed.append(success)
        ends.append(end)
    env.close()
    return Episodes(
        np.array(returns), np.array(lengths), np.array(landed), ends, time.perf_counter() - start
    )


def bootstrap_mean(values: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    """Percentile bootstrap 95 % interval of the mean."""
    means = rng.choice(values, size=(BOOTSTRAP_RESAMPLES, len(values))).mean(axis=1)
    return float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def bootstrap_difference(
    a: np.ndarray, b: np.ndarray, rng: np.random.Generator
) -> tuple[float, float]:
    """Percentile bootstrap 95 % interval of mean(a) - mean(b), the samples resampled apart."""
    diff = rng.choice(a, size=(BOOTSTRAP_RESAMPLES, len(a))).mean(axis=1) - rng.choice(
        b, size=(BOOTSTRAP_RESAMPLES, len(b))
    ).mean(axis=1)
    return float(np.percentile(diff, 2.5)), float(np.percentile(diff, 97.5))


def wilson(successes: int, n: int) -> tuple[float, float]:
    """Wilson score 95 % interval of a proportion."""
    p = successes / n
    centre = (p + Z95**2 / (2 * n)) / (1 + Z95**2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / (1 + Z95**2 / n)
    return centre - half, centre + half


def share(flags: np.ndarray) -> str:
    low, high = wilson(int(flags.sum()), len(flags))
    return f"{flags.mean():.1%} [{low:.1%}, {high:.1%}]"


def report(results: dict[str, Episodes], seeds: range, rng: np.random.Generator) -> str:
    rows = []
    for label, episodes in results.items():
        low, high = bootstrap_mean(episodes.returns, rng)
        n = len(episodes.returns)
        ends = ", ".join(f"{end} {episodes.ends.count(end) / n:.1%}" for end in ENDS)
        rows.append(
            [
                label,
                f"{episodes.returns.mean():.1f} [{low:.1f}, {high:.1f}]",
                share(episodes.returns >= SOLVED),
                share(episodes.landed),
                ends,
                f"{episodes.lengths.mean():.0f}",
                f"{episodes.seconds:.0f}",
            ]
        )
    header = ["env", "mean return [95%]", ">= 200 [95%]", "landed [95%]", "ends", "length", "s"]
    labels = list(results)
    goals = []
    for name, box2d_row, rlpipe_row in PAIRS:
        box2d, ours = results[labels[box2d_row]], results[labels[rlpipe_row]]
        ratio = ours.returns.mean() / box2d.returns.mean() - 1.0
        low, high = bootstrap_difference(ours.returns, box2d.returns, rng)
        points = (ours.returns >= SOLVED).mean() - (box2d.returns >= SOLVED).mean()
        met_mean = abs(ratio) <= GOAL_MEAN_RATIO
        met_share = abs(points) <= GOAL_SHARE_POINTS
        goals.append(
            [
                name,
                f"{ratio:+.1%} (difference {ours.returns.mean() - box2d.returns.mean():+.1f} "
                f"[{low:+.1f}, {high:+.1f}]): {'met' if met_mean else 'NOT met'}",
                f"{points * 100:+.1f} points: {'met' if met_share else 'NOT met'}",
            ]
        )
    goal_header = [
        "actions",
        "mean return vs Box2D (goal within 10 %)",
        ">= 200 (goal within 10 points)",
    ]
    return (
        f"Gymnasium's `heuristic(env, s)` (gymnasium.envs.box2d.lunar_lander, unmodified; it "
        f"reads rlpipe's observation, which follows Gymnasium's normalisation), one episode per "
        f"seed {seeds.start}..{seeds.stop - 1} on each env (`env.reset(seed=s)`). The simulators "
        f"draw their episodes from unrelated generators, so seed s is not the same episode on "
        f"both: the rows are independent samples, and the differences below carry unpaired "
        f"bootstrap intervals. Returns: percentile bootstrap ({BOOTSTRAP_RESAMPLES} resamples); "
        f"shares: Wilson 95 % intervals. Landed: at rest with both feet (each leg's lowest "
        f"corner) between the flags, rlpipe's success, applied to Box2D's bodies. Ends: at rest, "
        f"crash (the hull touched the ground), out (|x| >= 1), time limit (1000 steps). "
        f"Length: mean steps per episode; s: wall-clock seconds for the row.\n\n"
        + markdown_table(header, rows)
        + "\n\n"
        + markdown_table(goal_header, goals)
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        prog="python -m bench.heuristic_parity",
        description="Gymnasium's heuristic on Box2D LunarLander-v3 and on rlpipe/Lander-v0; "
        "writes the heuristic_parity section of bench/results.md.",
    )
    parser.add_argument("--seeds", type=int, default=DEFAULT_SEEDS, help="episodes per env")
    parser.add_argument("--first-seed", type=int, default=0, help="the first episode's seed")
    args = parser.parse_args()
    if args.seeds < 2:
        parser.error(f"--seeds={args.seeds} is not allowed: expected an integer >= 2")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    results = {}
    for label, (gym_id, kwargs) in ENVS.items():
        results[label] = fly(gym_id, kwargs, seeds)
        print(f"[heuristic_parity] {label}: mean {results[label].returns.mean():.1f}", flush=True)
    body = report(results, seeds, np.random.default_rng(0))
    command = COMMAND if args.seeds == DEFAULT_SEEDS else f"{COMMAND} --seeds {args.seeds}"
    if args.first_seed:
        command += f" --first-seed {args.first_seed}"
    write_section("heuristic_parity", body, command)
    print(body)


if __name__ == "__main__":
    main()
