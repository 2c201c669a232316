"""Deep Q-learning, composed from TorchRL parts (see components.py). One loop, top to bottom:

    collect a batch -> extend the replay buffer -> gradient updates (each followed by a
    target-network update) -> step epsilon -> evaluate the greedy policy every K frames ->
    log -> checkpoint

The gradient step is ``update()``. ``algo.train_on=episode_end`` swaps the replay buffer for the
student paper's scheme (each finished episode trained on once, newest transition first).
"""

from __future__ import annotations

import time

import torch
from tensordict.nn import TensorDictSequential
from torchrl.envs import RewardSum, TransformedEnv

from rlpipe import components, make
from rlpipe.config import RlpipeError
from rlpipe.dqn_parts import EpisodeStacks, Window, finite_q_table
from rlpipe.evaluate import run_episodes, save_video


class NonFiniteError(RlpipeError):
    """The loss or the gradient became NaN or infinite (a failure of the run, not of its input:
    exit code 1)."""

    exit_code = 1


def update(
    batch, loss_fn, optim, params, max_grad_norm, skip_nonfinite: bool = False
) -> dict[str, torch.Tensor]:
    """One gradient step on a mini-batch (the loss writes the new TD errors into ``batch``).

    A non-finite loss or gradient norm is never applied: the batch is skipped when
    ``skip_nonfinite``, else NonFiniteError stops the run (its last checkpoint stays good)."""
    value = loss_fn(batch)
    optim.zero_grad(set_to_none=True)
    value.backward()
    norm = torch.nn.utils.clip_grad_norm_(params, max_grad_norm or float("inf"))
    if not (torch.isfinite(value) and torch.isfinite(norm)):
        if not skip_nonfinite:
            bad = "loss/td" if not torch.isfinite(value) else "train/grad_norm"
            raise NonFiniteError(
                f"{bad} is {float((value if bad == 'loss/td' else norm).detach())}; "
                "allowed: finite values (lower algo.lr, set "
                "algo.max_grad_norm, or algo.on_nonfinite=skip)"
            )
        optim.zero_grad(set_to_none=True)
        return {"train/skipped_batches": torch.tensor(1.0)}
    optim.step()
    return {
        "loss/td": value.detach(),
        "train/grad_norm": norm.detach(),
        "train/skipped_batches": torch.tensor(0.0),
    }


def train(session) -> dict:
    cfg, algo = session.cfg, session.cfg.algo
    env = make.make_env(cfg.env, seed=cfg.seed)
    env = (
        env.append_transform(RewardSum())
        if isinstance(env, TransformedEnv)
        else TransformedEnv(env, RewardSum())
    )
    eval_env = make.make_env(
        cfg.env,
        num_envs=min(cfg.eval.num_envs, cfg.eval.episodes),
        seed=cfg.seed + make.EVAL_SEED_OFFSET,
    )
    actor = components.q_actor(algo, env)
    explore = components.exploration(algo, env)
    loss = components.dqn_loss(algo, actor)
    loss_fn = components.loss_value(loss, compile=algo.compile)
    target = components.target_updater(algo, loss)
    optim = components.optimizer(algo, loss)
    replay = components.replay_buffer(algo, cfg.collector.total_frames)
    stacks = EpisodeStacks() if algo.train_on == "episode_end" else None
    params = list(loss.value_network_params.values(True, True))
    progress = {"frames": session.start_frames, "episodes": 0, "updates": 0, "debt": 0.0}
    window = Window()
    if session.resume_state is not None:
        _restore(session.resume_state, actor, loss, optim, explore, replay, progress, window)
    collector = components.collector(
        cfg, env, TensorDictSequential(actor, explore), progress["frames"]
    )
    frames = progress["frames"]
    nxt = {
        k: _next(frames, every)
        for k, every in (
            ("eval", cfg.eval.every_frames),
            ("save", cfg.checkpoint.every_frames),
            ("log", cfg.logger.every_frames),
        )
    }
    tick, tick_frames, reached, last_eval = time.perf_counter(), frames, False, None

    def step(sample) -> None:
        try:
            out = update(
                sample,
                loss_fn,
                optim,
                params,
                algo.max_grad_norm,
                skip_nonfinite=algo.on_nonfinite == "skip",
            )
        except NonFiniteError as err:
            raise NonFiniteError(f"at frame {frames}: {err}") from None
        window.add(out)
        if out["train/skipped_batches"] > 0:
            return
        if algo.prioritized:
            replay.update_tensordict_priority(sample)
        target.step()
        progress["updates"] += 1

    for batch in collector:
        frames += batch.numel()
        progress["episodes"] += window.add_episodes(batch)
        learning = frames > cfg.collector.init_random_frames
        if stacks is not None:
            for episode in stacks.push(batch):
                if learning:
                    for start in range(episode.shape[0], 0, -algo.batch_size):
                        step(episode[max(start - algo.batch_size, 0) : start])
        else:
            replay.extend(batch.reshape(-1))
            if learning and len(replay) >= algo.batch_size:
                progress["debt"] += algo.updates_per_batch
                while progress["debt"] >= 1.0:
                    progress["debt"] -= 1.0
                    step(replay.sample())
        _step_exploration(algo, explore, replay, batch.numel(), frames, cfg, progress)
        if frames >= nxt["log"]:
            nxt["log"] = _next(frames, cfg.logger.every_frames)
            now = time.perf_counter()
            reached |= session.log(
                {
                    **window.flush(),
                    "train/epsilon": explore.eps.item(),
                    "train/updates": progress["updates"],
                    "train/episodes": progress["episodes"],
                    "time/fps": (frames - tick_frames) / (now - tick),
                },
                frames,
            )
            tick, tick_frames = now, frames
        if frames >= nxt["eval"]:
            nxt["eval"] = _next(frames, cfg.eval.every_frames)
            with session.evaluating():
                stats = run_episodes(eval_env, actor, cfg.eval.episodes)
            reached |= session.record_eval(stats.summary(), frames)
            last_eval = (frames, stats)
        if frames >= nxt["save"]:
            nxt["save"] = _next(frames, cfg.checkpoint.every_frames)
            session.save(
                frames, state(cfg, actor, loss, optim, explore, replay, progress, window, frames)
            )
        if (reached and cfg.eval.stop_at_goal) or session.stop_requested():
            break
        if frames >= cfg.collector.total_frames:
            break
    collector.shutdown()
    session.save(frames, state(cfg, actor, loss, optim, explore, replay, progress, window, frames))
    return _final(session, cfg, actor, eval_env, frames, progress)


def _final(session, cfg, actor, eval_env, frames, progress) -> dict:
    """The final evaluation (with videos where the env renders) and the run's summary."""
    render = eval_env.render if cfg.env.name == "lander" else None
    with session.evaluating():
        final = run_episodes(
            eval_env,
            actor,
            cfg.eval.episodes,
            record=cfg.eval.video_episodes if render else 0,
            render=render,
        )
    summary = {
        **final.summary(),
        "train/frames": frames,
        "train/updates": progress["updates"],
        "train/episodes": progress["episodes"],
    }
    fps = round(1.0 / eval_env.batch.task.control_dt) if render else 0
    for i, clip in enumerate(final.frames):
        path = save_video(clip, session.run.videos / f"final-{i}.mp4", fps=fps)
        session.tracker.wandb.log_video(f"eval/video_{i}", str(path), frames)
    if cfg.env.name in make.FINITE_ENVS:
        summary.update(finite_q_table(cfg, actor))
    session.record_eval(
        {k: v for k, v in summary.items() if k.startswith("eval/") and not isinstance(v, list)},
        frames,
    )
    return summary


def greedy_policy(cfg, state, env):
    """The greedy Q-network of a checkpoint, for `rlpipe eval`."""
    actor = components.q_actor(cfg.algo, env)
    actor.load_state_dict(state["actor"])
    return actor


def state(cfg, actor, loss, optim, explore, replay, progress, window, frames) -> dict:
    saved = {
        "actor": actor.state_dict(),
        "loss": loss.state_dict(),
        "optimizer": optim.state_dict(),
        "epsilon": explore.eps.item(),
        "progress": {**progress, "frames": frames},
        "recent_returns": list(window.recent),
    }
    if cfg.checkpoint.replay_buffer:
        saved["replay"] = replay.state_dict()
    return saved


def _restore(saved, actor, loss, optim, explore, replay, progress, window) -> None:
    actor.load_state_dict(saved["actor"])
    loss.load_state_dict(saved["loss"])
    optim.load_state_dict(saved["optimizer"])
    explore.eps.fill_(saved["epsilon"])
    progress.update(saved["progress"])
    window.recent.extend(saved["recent_returns"])
    if "replay" in saved:
        replay.load_state_dict(saved["replay"])


def _step_exploration(algo, explore, replay, batch_frames, frames, cfg, progress) -> None:
    if algo.epsilon_schedule == "linear":
        explore.step(batch_frames)
    else:  # the lecture lab's per-episode decay
        eps = max(algo.epsilon_end, algo.epsilon_start * algo.epsilon_decay ** progress["episodes"])
        explore.eps.fill_(eps)
    if algo.prioritized:  # importance-sampling exponent annealed to 1 over the run
        fraction = min(frames / cfg.collector.total_frames, 1.0)
        replay.sampler.beta = algo.beta_start + fraction * (1.0 - algo.beta_start)


def _next(frames: int, every: int) -> int:
    return (frames // every + 1) * every


ALGORITHM = make.Algorithm(train=train, policy=greedy_policy)
