"""SB3's DQN judged by rlpipe's own protocol (bench/sb3_protocol.py, what bench.dqn_vs_sb3
compares against): a short real run validates, confirms or not, and tests its delivered policy
on the test episodes, as an rlpipe run's summary.json would say."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("Box2D")


def test_an_sb3_run_goes_through_the_protocol():
    from bench.sb3_protocol import run_sb3

    summary = run_sb3(
        0,
        2000,
        (
            "eval.every_frames=1000",
            "eval.episodes=2",
            "eval.num_envs=2",
            "eval.confirm_episodes=2",
            "eval.test_episodes=3",
        ),
    )
    validations = [row["step"] for row in summary["rows"] if "eval/mean_return" in row]
    assert validations == [1000, 2000]
    assert [row["step"] for row in summary["rows"] if "final/mean_return" in row] == [2000]
    assert summary["eval/episodes"] == 3 and np.isfinite(summary["eval/mean_return"])
    assert summary["delivered/kind"] in ("confirmed", "best", "newest")
    assert summary["train/frames"] == 2000 and summary["delivered/frames"] in (1000, 2000)
