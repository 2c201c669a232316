"""A search on Ray tasks where no Ray runs yet: rlpipe starts its own local instance
(ray_init_config: loopback, this machine's CPUs, no dashboard) and shuts it down when the search
ends (test_ray.py runs the other tests on a Ray its module started, which rlpipe leaves alone).
Skipped where Ray is not installed (rlpipe[distributed]; CI installs it)."""

from __future__ import annotations

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'rlpipe[distributed]')")


def test_a_search_starts_its_own_ray_and_shuts_it_down(in_tmp):
    from test_tune import parallel_search

    if ray.is_initialized():  # another test's instance in this worker: not what is tested here
        ray.shutdown()
    parallel_search(in_tmp, "ray")
    assert not ray.is_initialized()
