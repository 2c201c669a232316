"""bench.paper_ladder on tiny real runs: every rung's overrides are valid, and the report reads
only keys a real run's summary has (its 5-seed run is hours: a missing key must fail here)."""

from __future__ import annotations

import json

import numpy as np

from bench import paper_ladder

TINY = (
    "env.num_envs=2",  # 32 steps a batch per world: episodes end (200 steps at most)
    "collector.total_frames=512",
    "collector.init_random_frames=64",
    "eval.every_frames=128",
    "eval.episodes=2",
    "eval.num_envs=2",
    "eval.confirm_episodes=2",
    "eval.test_episodes=3",
    "logger.every_frames=64",
    "checkpoint.every_frames=128",
    "algo.compile=false",  # the tuned rung compiles: its warm-up is not what this test is about
)


def test_the_ladder_reports_tiny_real_runs_of_its_rungs():
    ladder = paper_ladder.rungs(("+env.options.start_y=[150,250]",))
    assert [name for name, _, _ in ladder][:2] == ["the paper's agent", "+ the searched readings"]
    assert all("+env.options.start_y=[150,250]" in extra for _, _, extra in ladder[1:])
    picked = [ladder[4], ladder[5]]  # the paper's learner with every change but its own; tuned
    # and a run that stops on a non-finite loss (Adadelta's step blown up): it delivers nothing
    picked.append(("a learner that diverges", "paper_direct_landing", ("algo.lr=1e30",)))
    results = {
        (k, 0): paper_ladder.run(experiment, 0, (*extra, *TINY))
        for k, (_, experiment, extra) in enumerate(picked)
    }
    body, kept = paper_ladder.report(picked, results, 1, ["+env.options.start_y=[150,250]"])
    assert body.count("\n| ") == 1 + len(picked)  # the header and a row per rung
    assert "start_y=[150,250]" in body and body.count("- rung ") == len(picked)
    for rung, (_, record) in zip(kept[:2], sorted(results.items())):
        assert rung["test_success"] == [record["eval/success_rate"]]
        assert rung["frames"] == [512] and rung["wall_s"][0] > 0
        share = rung["training_success"][0]
        assert 0.0 <= share <= 1.0 and np.isfinite(share)  # a real run logs training successes
    diverged = results[2, 0]
    assert set(diverged) == {"diverged", "diverged/frame"} and diverged["diverged/frame"] <= 512
    assert kept[2]["test_success"] == [0.0] and kept[2]["diverged_at"] == [
        diverged["diverged/frame"]
    ]
    assert f"diverged ({diverged['diverged']} at frame" in body
    json.dumps(kept)  # what main() writes for notebook 05
