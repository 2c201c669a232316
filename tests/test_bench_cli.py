"""Every benchmark script takes --help: it prints its usage and runs nothing (results.md is
left as it is), so that `make bench`'s scripts can be learnt without hours of measurement."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import REPO

SCRIPTS = sorted(p.stem for p in (REPO / "bench").glob("*.py") if "def main(" in p.read_text())


def test_the_benchmarks_are_found():
    assert {"run_all", "bench_lander_env", "dqn_vs_sb3", "soak"} <= set(SCRIPTS)


@pytest.mark.parametrize("name", SCRIPTS)
def test_bench_script_help_prints_usage_and_runs_nothing(name):
    results = REPO / "bench" / "results.md"
    before = results.read_bytes()
    done = subprocess.run(
        [sys.executable, "-m", f"bench.{name}", "--help"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("usage:") and "--help" in done.stdout
    assert results.read_bytes() == before
