"""Every benchmark script takes --help: it prints its usage and runs nothing (results.md is
left as it is), so that `make bench`'s scripts can be learnt without hours of measurement."""

from __future__ import annotations

import runpy
import sys

import pytest

from conftest import REPO

SCRIPTS = sorted(p.stem for p in (REPO / "bench").glob("*.py") if "def main(" in p.read_text())


def test_the_benchmarks_are_found():
    assert {"run_all", "bench_lander_env", "dqn_vs_sb3", "soak"} <= set(SCRIPTS)


@pytest.mark.parametrize("name", SCRIPTS)
def test_bench_script_help_prints_usage_and_runs_nothing(name, monkeypatch, capsys):
    """``python -m bench.NAME --help``, run as that command runs it (the module as __main__),
    in this process: the libraries it imports are loaded once for all the scripts."""
    results = REPO / "bench" / "results.md"
    before = results.read_bytes()
    monkeypatch.setattr(sys, "argv", [f"bench/{name}.py", "--help"])
    monkeypatch.chdir(REPO)
    with pytest.raises(SystemExit) as done:
        runpy.run_module(f"bench.{name}", run_name="__main__", alter_sys=True)
    out = capsys.readouterr().out
    assert done.value.code in (0, None), capsys.readouterr().err[-2000:]
    assert out.startswith("usage:") and "--help" in out
    assert results.read_bytes() == before
