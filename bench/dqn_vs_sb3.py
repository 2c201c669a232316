"""rlpipe's DQN against Stable-Baselines3's DQN on Gymnasium's LunarLander-v3 (Box2D), same
machine, same run, 3 seeds each; plus rlpipe's time to solve the MuJoCo lander.

SB3 runs with the RL Zoo's tuned hyperparameters for LunarLander (n_timesteps 1e5, lr 6.3e-4,
batch 128, buffer 50000, learning_starts 0, gamma 0.99, target_update_interval 250,
train_freq 4, gradient_steps -1, exploration_fraction 0.12, exploration_final_eps 0.1,
net_arch [256, 256]). Both are evaluated the same way: every EVAL_EVERY frames, the greedy
policy's mean return over 100 episodes; the clocks stop during evaluation, so "train s to 200"
is training wall clock only (the total, evaluations included, is reported beside it).

    .venv/bin/python -m bench.dqn_vs_sb3 [--seeds 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from bench.common import markdown_table, run_experiment, write_section

GOAL = 200.0
EVAL_EVERY = 10_000
EVAL_EPISODES = 100
SB3_FRAMES = 100_000
ZOO = dict(
    learning_rate=6.3e-4,
    batch_size=128,
    buffer_size=50_000,
    learning_starts=0,
    gamma=0.99,
    target_update_interval=250,
    train_freq=4,
    gradient_steps=-1,
    exploration_fraction=0.12,
    exploration_final_eps=0.1,
    policy_kwargs=dict(net_arch=[256, 256]),
)


def run_sb3(seed: int) -> dict:
    """SB3's DQN with the Zoo's settings, greedy evaluation every EVAL_EVERY steps."""
    import torch
    from stable_baselines3 import DQN
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    torch.set_num_threads(1)
    eval_env = make_vec_env("LunarLander-v3", n_envs=10, seed=10_000 + seed)
    result = {"goal_frames": None, "goal_train_s": None, "goal_total_s": None}

    class Evaluate(BaseCallback):
        def __init__(self):
            super().__init__()
            self.eval_s, self.start = 0.0, time.perf_counter()

        def _on_step(self) -> bool:
            if self.num_timesteps % EVAL_EVERY == 0:
                t0 = time.perf_counter()
                mean, _ = evaluate_policy(
                    self.model, eval_env, n_eval_episodes=EVAL_EPISODES, deterministic=True
                )
                self.eval_s += time.perf_counter() - t0
                result.setdefault("curve", []).append((self.num_timesteps, float(mean)))
                if mean >= GOAL and result["goal_frames"] is None:
                    total = time.perf_counter() - self.start
                    result.update(
                        goal_frames=self.num_timesteps,
                        goal_total_s=total,
                        goal_train_s=total - self.eval_s,
                    )
            return True

    env = make_vec_env("LunarLander-v3", n_envs=1, seed=seed)
    model = DQN("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **ZOO)
    callback = Evaluate()
    model.learn(total_timesteps=SB3_FRAMES, callback=callback)
    total = time.perf_counter() - callback.start
    result.update(
        total_s=total,
        train_s=total - callback.eval_s,
        final_return=result["curve"][-1][1],
        frames=SB3_FRAMES,
    )
    return result


def run_rlpipe(experiment: str, seed: int, extra: list[str]) -> dict:
    """An rlpipe run through its CLI; the figures come from its summary.json."""
    s = run_experiment(experiment, seed, tuple(extra))
    return {
        "goal_frames": s.get("goal/frames"),
        "goal_train_s": s.get("goal/train_seconds"),
        "goal_total_s": s.get("goal/seconds"),
        "total_s": s["time/total_s"],
        "final_return": s["eval/mean_return"],
        "frames": s["train/frames"],
        "success_rate": s.get("eval/success_rate"),
    }


def _median(values):
    known = [v for v in values if v is not None]
    return statistics.median(known) if len(known) == len(values) else None


def _fmt(value, digits=0):
    return "not reached" if value is None else f"{value:.{digits}f}"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--skip-sb3", action="store_true")
    args = parser.parse_args()
    seeds = range(args.seeds)
    rows, table = {}, []
    box2d = ["eval.every_frames=10000", "eval.stop_at_goal=true"]
    runs = {
        "rlpipe lunarlander_box2d_dqn": lambda seed: run_rlpipe(
            "lunarlander_box2d_dqn", seed, box2d
        ),
        "SB3 DQN (RL Zoo)": None if args.skip_sb3 else run_sb3,
        "rlpipe lander_dqn (MuJoCo)": lambda seed: run_rlpipe("lander_dqn", seed, []),
    }
    loads = []
    for seed in seeds:  # interleaved by seed, so that compared runs meet the same load
        for name, run in runs.items():
            if run is not None:
                rows.setdefault(name, []).append(run(seed))
                loads.append(os.getloadavg()[1])
    for name, results in rows.items():
        for seed, r in zip(seeds, results):
            table.append(
                [
                    name,
                    seed,
                    _fmt(r["goal_frames"]),
                    _fmt(r["goal_train_s"]),
                    _fmt(r["goal_total_s"]),
                    _fmt(r["total_s"]),
                    _fmt(r["final_return"], 1),
                ]
            )
        table.append(
            [
                f"**{name} median**",
                "",
                _fmt(_median([r["goal_frames"] for r in results])),
                _fmt(_median([r["goal_train_s"] for r in results])),
                _fmt(_median([r["goal_total_s"] for r in results])),
                _fmt(_median([r["total_s"] for r in results])),
                "",
            ]
        )
    body = markdown_table(
        [
            "run",
            "seed",
            "frames to 200",
            "train s to 200",
            "total s to 200",
            "run s",
            "final return",
        ],
        table,
    )
    body += (
        f"\n\nLoad average (5 min) after each run: {min(loads):.1f} to {max(loads):.1f} "
        f"(2 cores; each run alone keeps about one busy, so above about 1.5 other work shared "
        f"the machine)."
    )
    sb3 = rows.get("SB3 DQN (RL Zoo)")
    if sb3:
        ours = _median([r["goal_train_s"] for r in rows["rlpipe lunarlander_box2d_dqn"]])
        theirs = _median([r["goal_train_s"] for r in sb3])
        reference = theirs if theirs is not None else _median([r["train_s"] for r in sb3])
        what = "time to 200" if theirs is not None else "whole 100k-step run (never reached 200)"
        ratio = None if ours is None else ours / reference
        body += (
            f"\n\nGoal: rlpipe reaches 200 in at most half of SB3's wall clock. SB3's "
            f"median {what}: {reference:.0f} s of training; rlpipe's median time to 200: "
            f"{_fmt(ours)} s; ratio {_fmt(ratio, 2)} (goal <= 0.5)."
        )
    (Path(__file__).with_name("dqn_vs_sb3.json")).write_text(json.dumps(rows, indent=1))
    write_section(
        "dqn_vs_sb3", body, command="make bench (or .venv/bin/python -m bench.dqn_vs_sb3)"
    )
    print(body)


if __name__ == "__main__":
    main()
