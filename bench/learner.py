"""Benchmark of DQN's learner against the machine's limit: updates per second of rlpipe's whole
update step (``rlpipe.algos.dqn.Learner.step``: sample from the prioritized buffer, loss,
backward, clip, optimizer step, priority update, target update) against a bare PyTorch loop of
the same network, batch and optimizer (uniform sampling from a tensor buffer, double DQN with
n-step targets, L2 loss, gradient clipping, Adam, soft target update), eager and compiled, all
in one run, interleaved round by round, on lander_dqn's settings.

    .venv/bin/python -m bench.learner [--updates N] [--rounds K] [--threads T ...] [--no-write]
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import os
import time

import torch
from torch import nn

import rlpipe  # noqa: F401  (MUJOCO_GL, Gymnasium ids)
from bench.common import markdown_table, write_section
from rlpipe.algos.dqn import Learner
from rlpipe.config import compose_run
from rlpipe.parts import nets, replay
from rlpipe.run import worlds

EXPERIMENT = "lander_dqn"
BUFFER = 100_000
COMMAND = ".venv/bin/python -m bench.learner"


def transitions(cfg, count: int):
    """``count`` random transitions of the lander's shapes, as the replay buffer holds them."""
    env = worlds.make_env(cfg.env, num_envs=1, seed=0)
    data = env.rollout(2, break_when_any_done=False).reshape(-1)[:1].expand(count).clone()
    generator = torch.Generator().manual_seed(0)
    data["observation"] = torch.randn(count, data["observation"].shape[-1], generator=generator)
    data["next", "observation"] = torch.randn_like(data["observation"])
    data["action"] = torch.randint(0, 4, (count,), generator=generator)
    data["next", "reward"] = torch.randn(count, 1, generator=generator)
    done = torch.rand(count, 1, generator=generator) < 0.005
    for key in ("done", "terminated"):
        data["next", key] = done
    data["next", "truncated"] = torch.zeros_like(done)
    data["steps_to_next_obs"] = torch.full((count, 1), cfg.algo.n_step)
    data["gamma"] = torch.full((count, 1), cfg.algo.gamma**cfg.algo.n_step)
    return data


def rlpipe_step(cfg, data, prioritized: bool | None = None, prefetch: int = 0):
    """rlpipe's Learner.step on a sample of its replay buffer (``prioritized``: override the
    preset's choice, to price the NumPy segment trees; ``prefetch``: TorchRL's sampling ahead
    in a thread)."""
    algo = (
        cfg.algo if prioritized is None else dataclasses.replace(cfg.algo, prioritized=prioritized)
    )
    env = worlds.make_env(cfg.env, num_envs=1, seed=0)
    actor = nets.q_actor(algo, env)
    buffer = replay.replay_buffer(algo, BUFFER, prefetch=prefetch)
    buffer.extend(data)
    learner = Learner(algo, actor, buffer)
    return lambda: learner.step(buffer.sample())


class BareQ(nn.Module):
    """The same dueling 128-128 network in plain PyTorch."""

    def __init__(self, obs: int, actions: int, hidden: list[int]):
        super().__init__()
        layers, width = [], obs
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        self.trunk = nn.Sequential(*layers)
        self.value, self.advantage = nn.Linear(width, 1), nn.Linear(width, actions)

    def forward(self, x):
        f = self.trunk(x)
        a = self.advantage(f)
        return self.value(f) + a - a.mean(-1, keepdim=True)


def bare_step(cfg, data, compiled: str):
    """A bare double-DQN update; ``compiled``: "no", "loss" (torch.compile of the loss and its
    backward) or "step" (of the whole update, optimizer included)."""
    algo = cfg.algo
    obs = data["observation"].shape[-1]
    online = BareQ(obs, 4, list(algo.hidden))
    target = copy.deepcopy(online)
    params, target_params = list(online.parameters()), list(target.parameters())
    optim = torch.optim.Adam(params, lr=algo.lr)
    s, s2 = data["observation"], data["next", "observation"]
    a, r = data["action"], data["next", "reward"].squeeze(-1)
    d = data["next", "terminated"].squeeze(-1).float()
    discount = algo.gamma**algo.n_step

    def loss_of(idx):
        with torch.no_grad():
            best = online(s2[idx]).argmax(-1, keepdim=True)
            y = r[idx] + discount * (1 - d[idx]) * target(s2[idx]).gather(-1, best).squeeze(-1)
        q = online(s[idx]).gather(-1, a[idx].unsqueeze(-1)).squeeze(-1)
        return ((q - y) ** 2).mean()

    def update(idx):
        loss = loss_of(idx)
        optim.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, algo.max_grad_norm)
        optim.step()
        with torch.no_grad():
            torch._foreach_lerp_(target_params, params, algo.tau)
        return loss

    if compiled == "loss":
        loss_of = torch.compile(loss_of)
    step = torch.compile(update) if compiled == "step" else update
    n = s.shape[0]
    return lambda: step(torch.randint(0, n, (algo.batch_size,)))


def rate(step, updates: int) -> float:
    start = time.perf_counter()
    for _ in range(updates):
        step()
    return updates / (time.perf_counter() - start)


def measure(threads: int, updates: int, rounds: int) -> dict[str, float]:
    torch.set_num_threads(threads)
    cfg = compose_run([f"experiment={EXPERIMENT}"]).cfg
    data = transitions(cfg, BUFFER)
    kind = "prioritized" if cfg.algo.prioritized else "uniform"
    other = "uniform" if cfg.algo.prioritized else "prioritized (NumPy segment trees)"
    steps = {
        f"rlpipe (Learner.step), {kind} replay as the preset": rlpipe_step(cfg, data),
        f"rlpipe (Learner.step), {other} replay": rlpipe_step(cfg, data, not cfg.algo.prioritized),
        f"rlpipe (Learner.step), {kind} replay, 3 batches prefetched": rlpipe_step(
            cfg, data, prefetch=3
        ),
        "bare PyTorch, eager": bare_step(cfg, data, "no"),
        "bare PyTorch, compiled loss": bare_step(cfg, data, "loss"),
        "bare PyTorch, compiled step": bare_step(cfg, data, "step"),
    }
    for step in steps.values():  # warm-up: compilation, allocator, caches
        rate(step, 50)
    best = dict.fromkeys(steps, 0.0)
    for _ in range(rounds):  # interleaved: each round meets the same load
        for name, step in steps.items():
            best[name] = max(best[name], rate(step, updates))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--updates", type=int, default=1000, help="updates per measurement")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds (best kept)")
    parser.add_argument(
        "--threads", type=int, nargs="+", default=[1, 2], help="torch intra-op threads"
    )
    parser.add_argument(
        "--no-write", action="store_true", help="print the section, leave results.md as it is"
    )
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    results = {t: measure(t, args.updates, args.rounds) for t in args.threads}
    load_after = os.getloadavg()[0]
    rows, goals = [], []
    for threads, best in results.items():
        reference = max(v for k, v in best.items() if k.startswith("bare"))
        for name, value in best.items():
            rows.append([threads, name, f"{value:,.0f}", f"{value / reference:.0%}"])
        ours = next(v for k, v in best.items() if k.endswith("as the preset"))
        verdict = "met" if ours >= 0.8 * reference else "NOT met"
        goals.append(f"{threads} thread(s): rlpipe {ours / reference:.0%} of the fastest bare loop "
                     f"(goal >= 80%: {verdict})")  # fmt: skip
    cfg = compose_run([f"experiment={EXPERIMENT}"]).cfg
    algo = cfg.algo
    body = "\n\n".join(
        [
            f"Updates per second, best of {args.rounds} interleaved rounds of {args.updates} "
            f"updates, {EXPERIMENT}'s learner: dueling {list(algo.hidden)}, batch "
            f"{algo.batch_size}, {algo.n_step}-step double DQN, L2 loss, Adam (lr {algo.lr}), "
            f"gradient norm clipped at {algo.max_grad_norm}, soft target update tau {algo.tau}, "
            f"a buffer of {BUFFER:,} transitions (prioritized: alpha {algo.alpha}; the bare loop "
            f"samples uniformly), rlpipe's loss compiled: {algo.compile}. The goal compares "
            "the preset's learner with the fastest bare loop. Load average "
            f"{load_before:.2f} before and {load_after:.2f} after (2 cores).",
            markdown_table(["threads", "learner", "updates/s", "of the fastest bare loop"], rows),
            "\n".join(f"- {g}" for g in goals),
        ]
    )
    print(body)
    if not args.no_write:
        write_section("learner", body, command=COMMAND)


if __name__ == "__main__":
    main()
