"""What the paper's objective prefers under each reading: the discounted return from the start
of three scripted ways to fly the direct landing, with the paper's delta rewards.

The paper's agent (gamma 0.9, the delta of rewards) learns whatever its
discounted return ranks first. If hovering in place out-scores a soft landing from the start,
a learner that fits Q well hovers, and the task as read is one the agent cannot be expected to
land (measured before: +1.43 for hovering against -0.72 for a scripted landing at rlpipe's default
readings). This bench measures that ranking for each reading of what the paper leaves open
(configs/tune/paper_direct_landing.yaml's axes, one at a time from the default), so that a search
over the readings (`rlpipe tune experiment=paper_direct_landing`) can start where the objective
at least does not rule landing out. It trains nothing: a ranking here is necessary for the
agent to land, not sufficient.

Policies (episodes as the task ends them; the time limit's tail, gamma^200 < 1e-9, is left out):

- land: the task's scripted descent-rate controller (envs/lander/heuristic.py), which lands;
- hover: the main engine on whenever the lander sinks (vy < 0), held upright: it stays near its
  start height to the time limit (or until the fuel runs out);
- fall: the neutral action throughout (engines off): it crashes.

    .venv/bin/python -m bench.paper_objective [--episodes 200]
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from bench.common import markdown_table, write_section
from bench.heuristic_parity import bootstrap_mean
from rlpipe.envs.lander.core import LanderBatch
from rlpipe.envs.lander.heuristic import (
    _paper_action,
    _paper_tilt,
    _turn_towards,
    heuristic_action,
)
from rlpipe.envs.lander.paper import SPEED_SCALE

COMMAND = ".venv/bin/python -m bench.paper_objective"
SEED = 2024
GAMMAS = (0.9, 0.99)
PAPER = {"delta_reward": True}  # the faithful preset's reward (configs/experiment)
RLPIPE_REWARD = {"outcome_reward": 100.0, "time_penalty": 0.05, "landing_shaping": 20.0}
"""bench.paper_ladder's rung 2 (+-100 outcomes, a cost per step, shaping towards a soft
touchdown): not a reading of the paper, a change of its reward, shown for comparison."""
READINGS: list[tuple[str, dict]] = [
    ("rlpipe's default readings", {}),
    ("start_y=[250, 350]", {"start_y": (250.0, 350.0)}),
    ("start_y=[150, 250]", {"start_y": (150.0, 250.0)}),
    ("start_y=[75, 150]", {"start_y": (75.0, 150.0)}),
    ("start_speed=0", {"start_speed": 0.0}),
    ("start_speed=30", {"start_speed": 30.0}),
    ("start_tilt=0", {"start_tilt": 0.0}),
    ("start_tilt=11", {"start_tilt": 11.0}),
    ("distance=hull", {"distance": "hull"}),
    ("log_floor=0.1", {"log_floor": 0.1}),
    ("log_floor=10", {"log_floor": 10.0}),
    ("max_steps=200", {"max_steps": 200}),
    ("fuel_capacity=5", {"fuel_capacity": 5.0}),
    ("fuel_capacity=20", {"fuel_capacity": 20.0}),
    ("start_y=[75, 150], log_floor=10", {"start_y": (75.0, 150.0), "log_floor": 10.0}),
    ("start_y=[75, 150], fuel_capacity=5", {"start_y": (75.0, 150.0), "fuel_capacity": 5.0}),
    ("speed_unit=px/frame", {"speed_unit": "px/frame"}),
    ("speed_unit=px/tick", {"speed_unit": "px/tick"}),
    ("start_y=[75, 150], speed_unit=px/frame",
     {"start_y": (75.0, 150.0), "speed_unit": "px/frame"}),
    ("start_y=[75, 150], speed_unit=px/tick", {"start_y": (75.0, 150.0), "speed_unit": "px/tick"}),
    ("(not the paper's) + rlpipe's reward terms", RLPIPE_REWARD),
    ("(not the paper's) + rlpipe's reward terms, start_y=[75, 150]",
     {**RLPIPE_REWARD, "start_y": (75.0, 150.0)}),
]  # fmt: skip
"""Each reading of the search space's axes away from the default, four pairs, and (last, marked)
the ladder's reward change. Left out: truncated_ends (it decides what the learner bootstraps
from, not the rewards an episode pays)."""


def hover(observation: np.ndarray) -> np.ndarray:
    vy = observation[:, 1] * SPEED_SCALE
    turn = _turn_towards(_paper_tilt(observation), np.zeros(observation.shape[0]))
    return _paper_action(vy < 0, turn, False)


POLICIES = {
    "land": lambda obs: heuristic_action(obs, "direct_landing"),
    "hover": hover,
    "fall": lambda obs: np.zeros(obs.shape[0], dtype=np.int64),
}


def rollout(policy, episodes: int, readings: dict) -> dict[str, np.ndarray]:
    """Per episode: the discounted return at each of GAMMAS, success, and steps."""
    batch = LanderBatch(episodes, "direct_landing", seed=SEED, **PAPER, **readings)
    observation = batch.reset()
    done = np.zeros(episodes, dtype=bool)
    success = np.zeros(episodes, dtype=bool)
    returns = np.zeros((len(GAMMAS), episodes))
    steps = np.zeros(episodes, dtype=np.int64)
    discount = np.ones((len(GAMMAS), 1))
    gammas = np.array(GAMMAS)[:, None]
    while not done.all():
        result = batch.step(policy(observation))
        live = ~done
        returns[:, live] += discount * result.reward[live][None].astype(np.float64)
        discount = discount * gammas  # the same step count for every live episode
        steps[live] += 1
        ending = live & (result.terminated | result.truncated)
        success |= ending & result.success
        done |= ending
        observation = result.observation
    batch.close()
    return {"returns": returns, "success": success, "steps": steps}


def interval(values: np.ndarray) -> tuple[float, float, float]:
    """Mean and its percentile bootstrap 95% interval (heuristic_parity's, seed 0)."""
    return float(values.mean()), *bootstrap_mean(values, np.random.default_rng(0))


def summary(firsts: list[tuple[str, float, str]]) -> str:
    """A line per gamma: how many of the paper's readings rank landing first."""
    lines = []
    for gamma in GAMMAS:
        paper = [best for name, g, best in firsts if g == gamma and "not the paper" not in name]
        changed = [best for name, g, best in firsts if g == gamma and "not the paper" in name]
        lines.append(
            f"- gamma {gamma}: landing ranks first under {paper.count('land')} of {len(paper)} "
            f"readings of the paper (hovering under {paper.count('hover')}); with rlpipe's "
            f"reward terms under {changed.count('land')} of {len(changed)}"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.paper_objective", description=__doc__)
    parser.add_argument("--episodes", type=int, default=200, help="start states per reading")
    parser.add_argument("--no-write", action="store_true", help="leave results.md as it is")
    args = parser.parse_args()
    if args.episodes < 2:
        parser.error(f"--episodes {args.episodes}: allowed: an integer >= 2")
    load_before = os.getloadavg()[0]
    rows, firsts = [], []
    for name, readings in READINGS:
        out = {p: rollout(fn, args.episodes, readings) for p, fn in POLICIES.items()}
        row = [name]
        for g in range(len(GAMMAS)):
            means = {p: interval(o["returns"][g]) for p, o in out.items()}
            row += [f"{m:+.2f} [{lo:+.2f}, {hi:+.2f}]" for m, lo, hi in means.values()]
            best = max(means, key=lambda p: means[p][0])
            row.append(best)
            firsts.append((name, GAMMAS[g], best))
        row += [f"{out['land']['success'].mean():.0%}", f"{out['land']['steps'].mean():.0f}"]
        rows.append(row)
        print(" | ".join(row), flush=True)
    header = ["reading"]
    for gamma in GAMMAS:
        header += [f"{p} (gamma {gamma})" for p in POLICIES] + [f"first at {gamma}"]
    header += ["land: landed", "land: steps"]
    body = "\n\n".join(
        [
            f"{args.episodes} start states per reading (LanderBatch seed {SEED}; the same starts "
            f"for the three policies), the faithful preset's delta rewards. Cells: the mean "
            f"discounted return from the start with its percentile bootstrap 95% interval; "
            f"'first': the policy the objective ranks first. land: the scripted descent-rate "
            f"controller; hover: the engine on whenever the lander sinks, upright; fall: engines "
            f"off. The objective is only a necessary condition: a reading under which hovering "
            f"ranks first from the start rules out that a learner that fits Q lands from there. "
            f"Load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after.",
            markdown_table(header, rows),
            summary(firsts),
        ]
    )
    print(body)
    if not args.no_write:
        write_section("paper_objective", body, command=f"{COMMAND} --episodes {args.episodes}")


if __name__ == "__main__":
    main()
