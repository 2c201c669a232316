"""What simple policies score on the paper's direct landing, touchdowns judged before the impact.

``.venv/bin/python -m bench.paper_touchdown [--episodes N]`` runs N direct-landing episodes
(one batched ``LanderBatch``, seed 2024) under the task's scripted controller, uniformly random
actions and each constant action, and writes its section of bench/results.md: the success rate
with its Wilson 95 % interval, and the median impact speed (|vy| just before the first contact)
of the successes and of the failed touchdowns. Before, touchdowns were judged at the
first contact, holding a turn "landed" about 4 % of episodes by crash-bounces; no policy that
does not brake should land now.
"""

from __future__ import annotations

import argparse

import numpy as np

from bench.common import markdown_table, write_section
from bench.heuristic_parity import wilson
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.heuristic import heuristic_action
from rlpipe.envs.lander.paper import UNITS_PER_PX

COMMAND = ".venv/bin/python -m bench.paper_touchdown"
DEFAULT_EPISODES = 1000
SEED = 2024
POLICIES = {
    "scripted (heuristic.py)": "scripted",
    "uniform random": "random",
    "neutral": 0,
    "accelerate": 1,
    "turn left": 2,
    "turn right": 3,
    "left + accelerate": 4,
    "right + accelerate": 5,
}


def run(policy: str | int, episodes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Success, touched and impact |vy| (px/s) of one episode per lander."""
    batch = LanderBatch(episodes, "direct_landing", seed=SEED)
    observation = batch.reset()
    rng = np.random.default_rng(SEED)
    done = np.zeros(episodes, dtype=bool)
    success = np.zeros(episodes, dtype=bool)
    touched = np.zeros(episodes, dtype=bool)
    impact = np.full(episodes, np.nan)
    impacts = batch.physics.impacts
    while not done.all():
        if policy == "scripted":
            action = heuristic_action(observation, "direct_landing")
        elif policy == "random":
            action = rng.integers(0, batch.task.num_actions, size=episodes)
        else:
            action = np.full(episodes, policy)
        result = batch.step(action)
        ending = ~done & (result.terminated | result.truncated)
        success |= ending & result.success
        landing = ending & impacts.touched
        touched |= landing
        impact[landing] = np.abs(impacts.q[landing, 6]) / UNITS_PER_PX
        done |= ending
        observation = result.observation
    batch.close()
    return success, touched, impact


def median(values: np.ndarray) -> str:
    return f"{np.median(values):.0f}" if values.size else "-"


def main() -> None:
    parser = argparse.ArgumentParser(
        prog="python -m bench.paper_touchdown",
        description="Success rates of simple policies on direct_landing; writes the "
        "paper_touchdown section of bench/results.md.",
    )
    parser.add_argument("--episodes", type=int, default=DEFAULT_EPISODES)
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes={args.episodes} is not allowed: expected an integer >= 1")
    rows = []
    for name, policy in POLICIES.items():
        success, touched, impact = run(policy, args.episodes)
        low, high = wilson(int(success.sum()), args.episodes)
        rows.append(
            [
                name,
                f"{success.mean():.1%} [{low:.1%}, {high:.1%}]",
                f"{touched.mean():.1%}",
                median(impact[success]),
                median(impact[touched & ~success]),
            ]
        )
        print(f"[paper_touchdown] {name}: {success.mean():.1%}", flush=True)
    header = [
        "policy",
        "landed [95%]",
        "touched down",
        "landings: median |vy|",
        "crashes: median |vy|",
    ]
    body = (
        f"Direct landing, {args.episodes} episodes per policy (LanderBatch seed {SEED}, the "
        "task's defaults), the touchdown judged on the lander just before its first contact (any "
        "part, any physics step). Touched down: episodes that ended on the ground (the others "
        "left the scene). Speeds in px/s, just before the first contact; the success test asks "
        "<= 30 px/s on each axis and a heading within 11.5 deg of upright.\n\n"
        + markdown_table(header, rows)
    )
    command = (
        COMMAND if args.episodes == DEFAULT_EPISODES else f"{COMMAND} --episodes {args.episodes}"
    )
    write_section("paper_touchdown", body, command)
    print(body)


if __name__ == "__main__":
    main()
