"""Benchmark of PQN's learner: updates per second of ``rlpipe.algos.pqn.epochs`` (lander_pqn's
epochs of shuffled mini-batches over one rollout: loss, backward, clipping, the non-finite
policy, RAdam) at 1 and 2 torch threads, interleaved round by round, best round kept. The
preset's ``threads`` is chosen on this figure (PQN trains between rollouts, so the learner has
both cores to itself).

    .venv/bin/python -m bench.pqn_learner [--rounds K] [--threads T ...] [--no-write]
"""

from __future__ import annotations

import argparse
import os
import time

import torch
from tensordict import TensorDict

import rlpipe  # noqa: F401  (MUJOCO_GL, Gymnasium ids)
from bench.common import markdown_table, write_section
from rlpipe.algos import pqn
from rlpipe.config import compose_run
from rlpipe.parts import losses, nets
from rlpipe.parts.episodes import Window
from rlpipe.parts.update import UpdateStep
from rlpipe.run import worlds

EXPERIMENT = "lander_pqn"
COMMAND = ".venv/bin/python -m bench.pqn_learner"


def rollout(cfg, env) -> TensorDict:
    """One rollout's transitions (frames_per_batch of them) of the lander's shapes, with random
    observations and targets: the learner's cost does not depend on their values."""
    n, generator = cfg.collector.frames_per_batch, torch.Generator().manual_seed(0)
    observations = env.observation_spec["observation"].shape[-1]
    return TensorDict(
        {
            "observation": torch.randn(n, observations, generator=generator),
            "action": torch.randint(0, 4, (n,), generator=generator),
            "value_target": torch.randn(n, generator=generator),
        },
        batch_size=[n],
    )


def one_rollout(cfg, env, flat):
    """The seconds of one call of pqn.epochs on ``flat`` by a fresh learner, and its updates."""
    algo = cfg.algo
    actor = nets.q_actor(algo, env)
    loss = losses.QLambdaLoss(actor)
    step = UpdateStep(actor.parameters(), losses.optimizer(algo, loss), algo)
    start = time.perf_counter()
    updates = pqn.epochs(flat, algo, loss, step, Window())
    return time.perf_counter() - start, updates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=10, help="interleaved rounds (best kept)")
    parser.add_argument(
        "--threads", type=int, nargs="+", default=[1, 2], help="torch intra-op threads"
    )
    parser.add_argument(
        "--no-write", action="store_true", help="print the section, leave results.md as it is"
    )
    args = parser.parse_args()
    cfg = compose_run([f"experiment={EXPERIMENT}"]).cfg
    env = worlds.make_env(cfg.env, num_envs=1, seed=0)
    flat = rollout(cfg, env)
    load_before = os.getloadavg()[0]
    best = dict.fromkeys(args.threads, 0.0)
    for round_ in range(args.rounds + 1):  # round 0 warms the allocator and caches
        for threads in args.threads:  # interleaved: each round meets the same load
            torch.set_num_threads(threads)
            seconds, updates = one_rollout(cfg, env, flat)
            if round_:
                best[threads] = max(best[threads], updates / seconds)
    load_after = os.getloadavg()[0]
    slowest = min(best.values())
    rows = [
        [threads, f"{rate:,.0f}", f"{rate / slowest:.2f}x", "yes" if threads == cfg.threads else ""]
        for threads, rate in best.items()
    ]
    algo = cfg.algo
    body = "\n\n".join(
        [
            f"Updates per second of {EXPERIMENT}'s learner over one rollout "
            f"({cfg.collector.frames_per_batch} transitions, {algo.epochs} epochs of mini-batches "
            f"of {algo.minibatch_size}: Q-network {list(algo.hidden)} with LayerNorm "
            f"{algo.layer_norm}, {algo.optimizer}, gradient norm clipped at "
            f"{algo.max_grad_norm}), best of {args.rounds} interleaved rounds. Load average "
            f"{load_before:.2f} before and {load_after:.2f} after (2 cores).",
            markdown_table(["threads", "updates/s", "against the slowest", "the preset's"], rows),
        ]
    )
    print(body)
    if not args.no_write:
        write_section("pqn_learner", body, command=COMMAND)


if __name__ == "__main__":
    main()
