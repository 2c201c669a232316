"""SB3's DQN judged by rlpipe's own protocol (bench/sb3_protocol.py, what bench.dqn_vs_sb3
compares against): a short real run validates, confirms or not, and tests its delivered policy
on the test episodes, as an rlpipe run's summary.json would say."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("Box2D")


TINY = (
    "eval.every_frames=1000",
    "eval.episodes=2",
    "eval.num_envs=2",
    "eval.confirm_episodes=2",
    "eval.test_episodes=3",
)


@pytest.fixture(scope="module")
def sb3_summary() -> dict:
    """One short real SB3 run through the protocol (both tests only read it)."""
    from bench.sb3_protocol import run_sb3

    return run_sb3(0, 2000, TINY)


def test_an_sb3_run_goes_through_the_protocol(sb3_summary):
    summary = sb3_summary
    validations = [row["step"] for row in summary["rows"] if "eval/mean_return" in row]
    assert validations == [1000, 2000]
    assert [row["step"] for row in summary["rows"] if "final/mean_return" in row] == [2000]
    assert summary["eval/episodes"] == 3 and np.isfinite(summary["eval/mean_return"])
    assert summary["delivered/kind"] in ("confirmed", "best", "newest")
    assert summary["train/frames"] == 2000 and summary["delivered/frames"] in (1000, 2000)


def test_the_comparison_reports_tiny_real_runs_of_both_libraries(
    sb3_summary, tmp_path, monkeypatch
):
    """bench.dqn_vs_sb3's tables, goals and curves on one tiny real run of each library (its
    5-seed run is hours: a key one library's summary lacks must fail here, not at its end)."""
    from bench import dqn_vs_sb3

    # the rlpipe run eager: torch.compile's warm-up is not what this test is about
    tiny = (*TINY, "collector.init_random_frames=200", "algo.compile=false")
    monkeypatch.setattr(dqn_vs_sb3, "run_experiment", _with(dqn_vs_sb3.run_experiment, tiny))
    results = {  # 2000-frame runs filed under the 100k budget, so that its goal line is drawn
        (100_000, "rlpipe"): [dqn_vs_sb3.run_rlpipe(0, 2000)],
        (100_000, "SB3 (RL Zoo)"): [sb3_summary],
    }
    table, lines, figures = dqn_vs_sb3.tables(results)
    assert table.count("\n") == 3 and len(lines) == 3  # 2 runs; 2 libraries and P(improvement)
    assert all(np.isfinite(f["train_s"]) and f["train_s"] > 0 for f in figures.values())
    (goal,) = dqn_vs_sb3.goals(figures, [100_000])
    assert "At 100k frames" in goal and goal.endswith(("met", "NOT met"))
    dqn_vs_sb3.plot(results, tmp_path / "curves.png")
    assert (tmp_path / "curves.png").stat().st_size > 0


def _with(run, extra):
    def run_with(experiment, seed, overrides=()):
        return run(experiment, seed, (*overrides, *extra))

    return run_with
