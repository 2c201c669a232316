"""The MuJoCo walker in rlpipe: its worlds seeded from the run's streams, the 16-state model
estimated from its rollouts, `rlpipe train experiment=walker_mujoco_policy_iteration` printing
the learned-model gait and playing it and the lecture's in physics, walks measured on the very
test episodes, and videos. Real MuJoCo physics throughout."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import torch

from conftest import cli
from rlpipe.analysis.policies import finite_policy_table
from rlpipe.analysis.walking import walk
from rlpipe.config import compose_run
from rlpipe.envs.cartoon_walker import TOGGLES
from rlpipe.envs.walker.abstraction import FALLEN
from rlpipe.run import evaluate, worlds
from rlpipe.run.seeding import stream
from rlpipe.tabular import gaits
from rlpipe.tabular.runs import TablePolicy

PI = "experiment=walker_mujoco_policy_iteration"
QUIET = ["logger.wandb.mode=disabled", "logger.progress=never"]
SMALL = ["eval.test_episodes=10", "eval.num_envs=10", "eval.video_episodes=0"]


def _cfg(*overrides: str):
    return compose_run([PI, *overrides]).cfg


def test_the_walker_is_registered_with_its_renderer():
    assert "walker" in worlds.ENVS and "walker" in worlds.MODEL_ENVS
    env = worlds.make_env(_cfg().env, num_envs=2, seed=stream(0, "test"))
    assert isinstance(env, evaluate.RENDERING_ENVS) and env.render_fps == 2  # 0.5 s an action
    assert env.batch.task.max_steps == 100  # the env's own limit, no second one around it
    env.close()


def test_walker_worlds_follow_the_runs_streams_and_resume_them():
    small = ["env.num_envs=4", "env.max_steps=5", "env.observation=joints"]
    cfg = _cfg(*small, "+env.options.start_state=3")
    first = worlds.training_env(cfg)
    again = worlds.training_env(cfg)
    other = worlds.training_env(_cfg("seed=1", *small, "+env.options.start_state=3"))
    rollout = first.rollout(15, break_when_any_done=False)  # three episodes per walker
    assert torch.equal(rollout["state"][:, 0], torch.full((4,), 3))  # start_state reached it
    saved = worlds.Generators(first).state_dict()
    following = first.reset()["observation"]
    resumed = worlds.training_env(cfg)
    worlds.Generators(resumed).load_state_dict(saved)
    assert torch.equal(resumed.reset()["observation"], following)
    start = again.reset()["observation"]
    assert not torch.equal(start, following)  # a resumed run does not replay its start
    assert not torch.equal(start, other.reset()["observation"])


def test_the_estimated_model_is_the_same_for_a_seed_and_differs_for_another():
    small = ["env.model_frames=800"]
    mdp, figures = worlds.estimated_world(_cfg(*small))
    again, _ = worlds.estimated_world(_cfg(*small))
    other, _ = worlds.estimated_world(_cfg("seed=1", *small))
    assert figures["model/frames"] == 800 and figures["model/legs_at_targets"] > 0.95
    assert np.array_equal(mdp.P, again.P) and np.array_equal(mdp.R, again.R)
    assert not np.array_equal(mdp.R, other.R)  # the transitions of the index barely vary
    assert mdp.terminal[FALLEN] and mdp.n_states == 17


def test_rlpipe_train_prints_the_learned_model_gait_and_plays_both_gaits(tmp_path, capsys):
    folder = tmp_path / "run"
    assert cli("train", PI, f"run_dir={folder}", *QUIET, *SMALL) == 0  # `rlpipe train`'s main
    out = capsys.readouterr().out
    summary = json.loads((folder / "summary.json").read_text())
    cycle = summary["gait/model"]
    printed = re.search(r"learned-model gait: ([\d ]+) \(from state 0", out)
    assert printed and [int(s) for s in printed.group(1).split()] == cycle
    verdict = "the same cycle" if summary["gait/same_cycle"] else "another cycle"
    assert f"the Cartoon Walker's gait: 1 2 3 7 4 8 12 13: {verdict}" in out
    assert summary["gait/same_cycle"] == gaits.same_cycle(cycle, gaits.LECTURE_GAIT)
    # the gait is a closed cycle of the policy: each state's action toggles into the next
    policy = summary["result/policy"]
    for state, following in zip(cycle, cycle[1:] + cycle[:1]):
        assert state ^ TOGGLES[policy[state]] == following
    # both gaits walk forward in physics on the same test episodes, none falls
    assert summary["eval/mean_return"] > 200 and summary["lecture/mean_return"] > 200
    assert summary["eval/mean_length"] == summary["lecture/mean_length"] == 100
    assert summary["train/frames"] == summary["model/frames"] == 12800
    # the delivered table is the policy in every leg state
    assert finite_policy_table(str(folder)).tolist() == policy[:16]


def test_lecture_policy_walks_the_lecture_gait():
    walker_policy = gaits.lecture_policy(0.9)
    state, seen = 0, []
    for _ in range(9):
        state ^= TOGGLES[walker_policy[state]]
        seen.append(state)
    assert gaits.same_cycle(seen[:8], gaits.LECTURE_GAIT)
    assert gaits.same_cycle([1, 2, 3], [3, 1, 2]) and not gaits.same_cycle([1, 2, 3], [1, 3, 2])


def test_walks_are_measured_on_the_very_test_episodes():
    cfg = _cfg()
    env = worlds.make_env(cfg.env, num_envs=4, seed=stream(0, "test"))
    policy = TablePolicy(gaits.lecture_policy(0.9))
    played = evaluate.run_episodes(env, policy, 10)  # 3 rounds of walk's on 4 walkers
    worlds.reseed(env, stream(0, "test"))
    walked = walk(env, policy, 10)
    per_metre = env.batch.task.reward_per_metre
    env.close()
    assert np.allclose(walked.returns, played.returns) and walked.seconds.tolist() == [50.0] * 10
    # the lecture's gait walks at about 0.09 m/s, earning 56 per metre and never falling
    assert np.all((walked.speeds > 0.08) & (walked.speeds < 0.11)) and not walked.fell.any()
    assert np.allclose(walked.returns, per_metre * walked.distances, rtol=1e-4)
    figures = walked.summary()
    assert figures["walk/mean_speed_low"] <= figures["walk/mean_speed"]
    assert figures["walk/fall_rate"] == 0.0


def test_a_walker_run_records_its_video(tmp_path, renderer):
    folder = tmp_path / "run"
    args = ["env.model_frames=400", "eval.test_episodes=1", "eval.num_envs=1"]
    assert cli("train", PI, f"run_dir={folder}", *QUIET, *args, "eval.video_episodes=1") == 0
    assert (folder / "videos" / "final-0.mp4").stat().st_size > 0
    assert "video/skipped" not in json.loads((folder / "summary.json").read_text())


@pytest.mark.parametrize("walker_env", ["walker_mujoco_reinforce", "walker_mujoco_ppo"])
def test_policy_gradients_on_the_walker_deliver_a_policy(walker_env, tmp_path):
    folder = tmp_path / "run"
    args = ["collector.total_frames=800", "collector.frames_per_batch=400", "env.num_envs=4"]
    args += ["eval.episodes=2", "eval.every_frames=400", *SMALL]
    # the reference's model from 1,600 frames (the preset's 12,800 take ~8 s more): ~243 on
    # seeds 0-3, as from 12,800
    args += ["env.model_frames=1600"] if walker_env.endswith("reinforce") else []
    args += ["algo.minibatch_size=100"] if walker_env.endswith("ppo") else []
    assert cli("train", f"experiment={walker_env}", f"run_dir={folder}", *QUIET, *args) == 0
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["eval/episodes"] == 10 and summary["train/frames"] == 800
    if walker_env.endswith("reinforce"):  # policy iteration's reference on the same model
        assert summary["reference/policy_iteration_return"] > 0
