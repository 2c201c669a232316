"""Benchmarks. Each script measures a goal against a baseline in the same run and writes its
section of bench/results.md (see bench.common.write_section)."""
