"""bench.paper_objective: the discounted returns it ranks the readings by are the returns of the
episodes the task plays (checked against one lander stepped alone)."""

from __future__ import annotations

import numpy as np
import pytest

from bench import paper_objective
from rlpipe.envs.lander.core import LanderBatch


@pytest.mark.parametrize("policy", ["land", "hover", "fall"])
def test_the_discounted_returns_are_those_of_the_episodes_played(policy):
    readings = {"start_y": (75.0, 150.0), "max_steps": 120}
    out = paper_objective.rollout(paper_objective.POLICIES[policy], 3, readings)
    # the same three starts, one step at a time, each lander summed by hand until its own end
    batch = LanderBatch(3, "direct_landing", seed=paper_objective.SEED, delta_reward=True,
                        **readings)  # fmt: skip
    observation = batch.reset()
    rewards, ended, success = [[] for _ in range(3)], np.zeros(3, bool), np.zeros(3, bool)
    while not ended.all():
        result = batch.step(paper_objective.POLICIES[policy](observation))
        for i in np.flatnonzero(~ended):
            rewards[i].append(float(result.reward[i]))
        ending = ~ended & (result.terminated | result.truncated)
        success |= ending & result.success
        ended |= ending
        observation = result.observation
    batch.close()
    for g, gamma in enumerate(paper_objective.GAMMAS):
        expected = [sum(r * gamma**t for t, r in enumerate(episode)) for episode in rewards]
        assert out["returns"][g] == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert out["steps"].tolist() == [len(episode) for episode in rewards]
    assert out["success"].tolist() == success.tolist()
    if policy == "land":  # the scripted controller lands these starts; falling never does
        assert success.all()
    if policy == "fall":
        assert not success.any()
