"""Runs of the finite worlds: dynamic programming and tabular learners as rlpipe experiments.

A DP run solves the world's own model and logs one row per sweep (step = sweep: DP collects no
frames); a learner run logs its learning curve against the DP answer (step = frames). Both
evaluate the greedy policy in the simulator, print the tables as the texts number the states,
and keep the tables in summary.json (``result/V``, ``result/Q``, ``result/policy``).
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDictBase

from rlpipe.run import worlds
from rlpipe.run.evaluate import recorded_episodes, run_episodes
from rlpipe.run.protocol import Protocol
from rlpipe.run.seeding import stream
from rlpipe.run.session import Algorithm

from . import dp, gaits, learners


class TablePolicy:
    """Acts from a table over states: [S] actions (greedy) or [S, A] probabilities."""

    def __init__(self, table):
        table = torch.as_tensor(np.asarray(table))
        self.probs = table.double() if table.ndim == 2 else None
        self.actions = table.long() if table.ndim == 1 else None

    def __call__(self, td: TensorDictBase) -> TensorDictBase:
        state = td["state"]
        if self.actions is not None:
            return td.set("action", self.actions[state])
        return td.set("action", torch.multinomial(self.probs[state], 1).squeeze(-1))


def _dp_policy_table(cfg, mdp, result):
    if cfg.algo.name == "policy_evaluation" and cfg.algo.policy == "random":
        return dp.uniform_policy(mdp)
    return result.policy


def solve(cfg, mdp) -> dp.TabularResult:
    a = cfg.algo
    if a.name == "policy_evaluation":
        policy = (
            dp.uniform_policy(mdp)
            if a.policy == "random"
            else dp.value_iteration(mdp, a.gamma, a.tol, a.max_iterations).policy
        )
        return dp.policy_evaluation(
            mdp, policy, a.gamma, method=a.method, tol=a.tol, max_iterations=a.max_iterations
        )
    solver = getattr(dp, a.name)
    return solver(mdp, a.gamma, tol=a.tol, max_iterations=a.max_iterations)


def train_dp(session) -> dict:
    cfg = session.cfg
    estimated = cfg.env.name in worlds.MODEL_ENVS  # the walker: a model from its rollouts
    mdp, model = worlds.estimated_world(cfg) if estimated else (worlds.finite_world(cfg.env), {})
    result = solve(cfg, mdp)
    for sweep, delta in enumerate(result.deltas, start=1):
        session.log({"train/delta": delta}, sweep)
    table = _dp_policy_table(cfg, mdp, result)
    session.checkpointed({"solution": Solution(result, table)})
    session.save(0)
    # No learning, nothing to select: the solution's policy plays the test episodes.
    ev = cfg.eval
    env = worlds.episodes_env(cfg, "test", ev.test_episodes)
    try:
        policy, videos = TablePolicy(table), session.run.videos
        done = recorded_episodes(env, policy, ev.test_episodes, ev.video_episodes, videos, "final")
        for i, video in enumerate(done.videos):
            session.tracker.wandb.log_video(f"eval/video_{i}", str(video), result.iterations)
        figures = done.stats.summary()
        session.record(figures, result.iterations, prefix="final")
        summary = {
            **figures,
            "train/iterations": result.iterations,
            "train/frames": model.get("model/frames", 0),
            **model,
            **tables(result),
            **({"video/skipped": done.skipped} if done.skipped else {}),
        }
        title = f"{cfg.algo.name} on {cfg.env.name}, gamma={cfg.algo.gamma}"
        if estimated:
            title += f", on the 16-state model estimated from {model['model/frames']:,} frames"
        print(format_tables(mdp, result, title=title))
        if estimated:
            summary |= _compare_gaits(session, mdp, table, env, figures, result.iterations)
    finally:
        env.close()
    return summary


def _compare_gaits(session, mdp, table, env, learned: dict, step: int) -> dict:
    """Print the learned-model gait beside the lecture's, and play the lecture's gait on the
    same test episodes in physics (``lecture/*``)."""
    cfg = session.cfg
    lines, figures = gaits.compare(mdp, table, cfg.algo.gamma)
    worlds.reseed(env, stream(cfg.seed, "test"))
    lecture = TablePolicy(gaits.lecture_policy(cfg.algo.gamma))
    played = run_episodes(env, lecture, cfg.eval.test_episodes).summary("lecture")
    session.record(played, step)
    lines.append(
        f"in physics, {cfg.eval.test_episodes} test episodes (95% intervals): the learned-model "
        f"gait returns {_interval(learned, 'eval')}, the lecture's {_interval(played, 'lecture')}"
    )
    print("\n".join(lines))
    return {**figures, **played}


def _interval(figures: dict, prefix: str) -> str:
    low, high = figures[f"{prefix}/mean_return_low"], figures[f"{prefix}/mean_return_high"]
    return f"{figures[f'{prefix}/mean_return']:.1f} [{low:.1f}, {high:.1f}]"


def train_learner(session) -> dict:
    cfg = session.cfg
    mdp = worlds.finite_world(cfg.env)
    reference = learners.reference(cfg, mdp)
    env = worlds.make_env(cfg.env, seed=stream(cfg.seed, "train", 0))
    learner = learners.make_learner(
        cfg.algo, mdp.n_states, mdp.n_actions, stream(cfg.seed, "explore"), reference.policy_table
    )
    session.checkpointed({"learner": learner, "env_generators": worlds.Generators(env)})
    protocol = Protocol(session)
    frames = start = session.state.progress.frames
    next_eval = _next(frames, cfg.eval.every_frames)
    next_save = _next(frames, cfg.checkpoint.every_frames)
    steps = learner.learn(
        env, cfg.collector.total_frames, start, cfg.logger.every_frames, reference
    )
    validated = None
    for frames, metrics in steps:
        session.state.progress.frames = frames
        session.log(metrics, frames)
        if frames >= next_eval:
            next_eval = _next(frames, cfg.eval.every_frames)
            distance = learners.distance(learner.result(), reference, "eval")
            validated = frames
            confirmed = protocol.validate(_greedy(cfg, learner, reference), frames, distance)
            if confirmed and cfg.eval.stop_at_goal:
                break
        if session.stop_requested():
            break
        if frames >= next_save:
            next_save = _next(frames, cfg.checkpoint.every_frames)
            session.save(frames)
    distance = learners.distance(learner.result(), reference, "eval")
    if validated != frames and not session.stop_requested():
        protocol.validate(_greedy(cfg, learner, reference), frames, distance)
    session.save(frames)  # the last written at these frames (bookkeeping.Bookkeeping.finish)
    final = protocol.final(frames, lambda saved, _: learner_policy(cfg, saved, None))
    result = learner.result()
    print(
        format_tables(mdp, result, title=f"{cfg.algo.name} on {cfg.env.name} after {frames} frames")
    )
    return {**final, **distance, "train/frames": frames, **tables(result)}


def _next(frames: int, every: int) -> int:
    return (frames // every + 1) * every


def _greedy(cfg, learner, reference) -> TablePolicy:
    """The learner's greedy policy now (TD(0) only predicts: the policy it follows)."""
    table = reference.policy_table if cfg.algo.name == "td0" else learner.result().policy
    return TablePolicy(table)


def tables(result: dp.TabularResult) -> dict:
    Q = np.where(np.isfinite(result.Q), result.Q, None)
    return {
        "result/V": result.V.tolist(),
        "result/Q": Q.tolist(),
        "result/policy": np.asarray(result.policy).tolist(),
    }


class Solution:
    """A solver's tables and its policy's table, as the module a DP run's checkpoint holds."""

    def __init__(self, result: dp.TabularResult, table):
        self.saved = {"tables": tables(result), "policy_table": np.asarray(table).tolist()}

    def state_dict(self) -> dict:
        return self.saved

    def load_state_dict(self, saved: dict) -> None:
        self.saved = saved


def dp_policy(cfg, modules, env):
    return TablePolicy(modules["solution"]["policy_table"])


def learner_policy(cfg, modules, env):
    saved = modules["learner"]
    learner = learners.make_learner(
        cfg.algo, *np.shape(saved["Q"]), seed=cfg.seed, policy_table=saved.get("policy_table")
    )
    learner.load_state_dict(saved)
    if cfg.algo.name == "td0":
        return TablePolicy(learner.policy_table)
    return TablePolicy(learner.result().policy)


def format_tables(mdp, result: dp.TabularResult, title: str) -> str:
    """The values, Q-table and greedy policy, states labelled as the texts number them."""
    lines = [title]
    grid = getattr(mdp, "grid_shape", None)
    if grid is not None:
        lines.append("V (as the grid):")
        for row in result.V.reshape(grid):
            lines.append("  " + " ".join(f"{v:7.2f}" for v in row))
        arrows = np.array(["^", ">", "v", "<"])[np.asarray(result.policy)]
        arrows[mdp.terminal] = "*"
        lines.append("greedy policy (* goal):")
        lines += ["  " + " ".join(row) for row in arrows.reshape(grid)]
        return "\n".join(lines)
    width = max(8, *(len(a) + 1 for a in mdp.action_labels))
    head = "state".ljust(width) + "".join(f"{s:>8}" for s in mdp.state_labels)
    lines.append(head)
    for a, label in enumerate(mdp.action_labels):
        lines.append(f"Q {label}".ljust(width) + "".join(f"{q:8.2f}" for q in result.Q[:, a]))
    lines.append("V".ljust(width) + "".join(f"{v:8.2f}" for v in result.V))
    lines.append(
        "policy".ljust(width) + "".join(f"{mdp.action_labels[p][:7]:>8}" for p in result.policy)
    )
    return "\n".join(lines)


DP = Algorithm(
    train=train_dp,
    policy=dp_policy,
    envs=worlds.FINITE_ENVS + worlds.MODEL_ENVS,
    training_returns=False,
)
LEARNER = Algorithm(
    train=train_learner, policy=learner_policy, envs=worlds.FINITE_ENVS, training_returns=False
)
