"""`make bench`: every benchmark, one after the other, each writing its section of results.md.

Run on a quiet machine: the figures are wall-clock ratios measured in the same run.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time

BENCHMARKS = [
    "bench.bench_lander_env",
    "bench.bench_walker_env",
    "bench.heuristic_parity",
    "bench.paper_touchdown",
    "bench.paper_objective",
    "bench.dqn_vs_sb3",
    "bench.dqn_variants",
    "bench.dqn_goals",
    "bench.q_side_by_side",
    "bench.learner",
    "bench.time_budget",
    "bench.paper_ladder",
    "bench.lab",
    "bench.pg_learning",
    "bench.walker_learning",
    "bench.scaling",
    "bench.tune_search",
    "bench.soak",
]


def main() -> None:
    short = [name.split(".")[-1] for name in BENCHMARKS]
    parser = argparse.ArgumentParser(
        description="Every benchmark, one after the other, each rewriting its section of "
        "bench/results.md (hours on 2 cores: run it on a quiet machine). Each benchmark takes "
        "its own --help: python -m bench.NAME --help.",
    )
    parser.add_argument("only", nargs="*", metavar="NAME", help="only these: " + ", ".join(short))
    only = parser.parse_args().only
    unknown = sorted(set(only) - set(short))
    if unknown:
        parser.error(f"unknown benchmark {', '.join(unknown)}; allowed: {', '.join(short)}")
    for name in BENCHMARKS:
        if only and name.split(".")[-1] not in only:
            continue
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError:
            print(f"[bench] {name}: not present, skipped", flush=True)
            continue
        start = time.perf_counter()
        print(f"[bench] {name} ...", flush=True)
        saved, sys.argv = sys.argv, [name]
        try:
            module.main()
        finally:
            sys.argv = saved
        print(f"[bench] {name}: {time.perf_counter() - start:.0f} s", flush=True)


if __name__ == "__main__":
    main()
