"""bench.common.RunStore: a bench's finished runs on disk, reused by a rerun and shared by
processes working through the same list."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from bench import common


def _store(tmp_path, monkeypatch, fresh=False, inputs=common.RUN_INPUTS):
    monkeypatch.setattr(common, "__file__", str(tmp_path / "common.py"))
    return common.RunStore("section", fresh=fresh, inputs=inputs)


def test_a_finished_run_is_reused_and_fresh_forgets_it(tmp_path, monkeypatch):
    calls = []

    def run(x):
        calls.append(x)
        return {"value": x}

    store = _store(tmp_path, monkeypatch)
    first = store.run("100-SB3 (RL Zoo)-seed0", run, 3)
    again = store.run("100-SB3 (RL Zoo)-seed0", run, 4)
    assert calls == [3] and first == again and first["value"] == 3
    assert first["cpus"] == sorted(os.sched_getaffinity(0)) and "load/before" in first
    assert not list(store.folder.glob("*.claim"))  # the claim went with the run
    store = _store(tmp_path, monkeypatch, fresh=True)
    assert store.get("100-SB3 (RL Zoo)-seed0") is None
    assert store.run("100-SB3 (RL Zoo)-seed0", run, 5)["value"] == 5 and calls == [3, 5]


def test_a_run_claimed_by_a_live_process_is_skipped_a_dead_ones_claim_is_taken(
    tmp_path, monkeypatch
):
    store = _store(tmp_path, monkeypatch)
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        store.path("k", ".claim").write_text(str(live.pid))
        assert store.run("k", lambda: {"value": 1}) is None  # the other process's
        assert store.get("k") is None
    finally:
        live.kill()
        live.wait()
    assert store.run("k", lambda: {"value": 2})["value"] == 2  # its holder is gone


def test_a_failed_run_leaves_neither_record_nor_claim(tmp_path, monkeypatch):
    store = _store(tmp_path, monkeypatch)

    def crash():
        raise RuntimeError("run failed")

    with pytest.raises(RuntimeError, match="run failed"):
        store.run("k", crash)
    assert store.get("k") is None and not list(store.folder.iterdir())


def test_a_run_of_other_code_is_redone(tmp_path, monkeypatch):
    monkeypatch.setattr(common, "ROOT", tmp_path)
    (tmp_path / "code").mkdir()
    (tmp_path / "code" / "learner.py").write_text("lr = 1e-3\n")
    store = _store(tmp_path, monkeypatch, inputs=("code",))
    assert store.run("k", lambda: {"value": 1})["value"] == 1
    assert _store(tmp_path, monkeypatch, inputs=("code",)).get("k")["value"] == 1  # same code
    (tmp_path / "code" / "learner.py").write_text("lr = 5e-4\n")  # uncommitted edits count
    store = _store(tmp_path, monkeypatch, inputs=("code",))
    assert store.get("k") is None
    assert store.run("k", lambda: {"value": 2})["value"] == 2


def test_run_many_returns_every_run_and_keeps_the_others_when_one_fails(tmp_path, monkeypatch):
    store = _store(tmp_path, monkeypatch)
    jobs = {f"seed{s}": (lambda s: {"seed": s}, s) for s in range(3)}
    assert {k: r["seed"] for k, r in store.run_many(jobs, workers=2).items()} == {
        "seed0": 0,
        "seed1": 1,
        "seed2": 2,
    }

    def crash():
        raise RuntimeError("seed 3 failed")

    jobs = {"seed3": (crash,), "seed4": (lambda: {"seed": 4},)}
    with pytest.raises(RuntimeError, match="seed 3 failed"):
        store.run_many(jobs, workers=1)
    assert store.get("seed4")["seed"] == 4  # run after the failure, kept


def test_run_many_ends_with_one_line_while_another_process_holds_a_run(tmp_path, monkeypatch):
    store = _store(tmp_path, monkeypatch)
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        store.path("seed1", ".claim").write_text(str(live.pid))
        with pytest.raises(SystemExit, match="another process holds them"):
            store.run_many({"seed0": (dict,), "seed1": (dict,)})
        assert store.get("seed0") is not None  # its own run is kept
    finally:
        live.kill()
        live.wait()


def test_a_bench_rerun_reuses_its_stored_real_runs(tmp_path, monkeypatch, capsys):
    """bench.pg_learning on one tiny real walker run, twice: the second trains nothing. The
    bench runs here (its main, as `python -m bench.pg_learning` runs it); its run is a real
    `rlpipe train` process, as always."""
    from bench import pg_learning
    from conftest import REPO

    argv = [
        "pg_learning", "--seeds", "1", "--experiments", "walker_reinforce", "--no-write",
        "--override", "walker_reinforce:collector.total_frames=1000",
    ]  # fmt: skip
    monkeypatch.setenv("RLPIPE_BENCH_RAW", str(tmp_path))
    monkeypatch.setattr(sys, "argv", argv)
    monkeypatch.chdir(REPO)
    pg_learning.main()
    first = capsys.readouterr()
    (stored,) = (tmp_path / "pg_learning").glob("walker_reinforce-seed0-*.json")
    assert "[pg_learning] walker_reinforce-seed0-" in first.out  # it ran
    pg_learning.main()
    again = capsys.readouterr()
    assert "[pg_learning] walker_reinforce" not in again.out  # reused, not rerun

    def seed_rows(out: str) -> list[str]:  # the per-seed table: | seed | test return | ...
        return [line for line in out.splitlines() if line.startswith("| 0 | ")]

    assert len(seed_rows(first.out)) == 1
    assert seed_rows(again.out) == seed_rows(first.out)  # the same run, reported again
    assert stored.exists()


def _imported(path) -> set[str]:
    """The rlpipe/bench/envs modules a file imports anywhere (functions' bodies included)."""
    import ast

    tree, found = ast.parse(path.read_text()), set()
    package = ".".join(path.relative_to(common.ROOT).with_suffix("").parts[:-1])
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parent, *([base] if base else [])])
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)
    return {name for name in found if name.split(".")[0] in {"rlpipe", "bench", "envs"}}


def test_what_the_store_ignores_is_imported_by_no_training_module():
    """NOT_RUN_INPUTS may change without redoing stored runs only if no run reads them: follow
    every import (at any depth of any function) from every module a training run can load (all
    of rlpipe but its analysis wing and the command line, the envs, the SB3 shim and the benches'
    run helper) and find none of them."""
    root = common.ROOT
    modules = {
        ".".join(p.relative_to(root).with_suffix("").parts).removesuffix(".__init__"): p
        for top in ("rlpipe", "envs", "bench")
        for p in (root / top).rglob("*.py")
    }
    ignored = {
        ".".join(Path(entry).with_suffix("").parts)
        for entry in common.NOT_RUN_INPUTS
        if entry.endswith(".py")
    }
    assert ignored and ignored <= set(modules)
    start = [
        name
        for name in modules
        if name.startswith(("rlpipe.", "envs."))
        and not name.startswith(("rlpipe.analysis", "rlpipe.cli"))
    ] + ["bench.sb3_protocol", "bench.common"]
    seen, todo = set(), list(start)
    while todo:
        name = todo.pop()
        if name in seen or name not in modules:
            continue
        seen.add(name)
        todo.extend(_imported(modules[name]))
    assert "rlpipe.run.session" in seen and "bench.sb3_protocol" in seen
    assert not seen & ignored, sorted(seen & ignored)
    # `rlpipe train`: its command-line function imports none of the analysis wing either
    import ast
    import inspect

    from rlpipe import cli

    train = ast.parse(inspect.getsource(cli._train))
    names = [n.module for n in ast.walk(train) if isinstance(n, ast.ImportFrom)]
    assert names and not [n for n in names if n.startswith("rlpipe.analysis")]


def test_the_training_success_share_weights_each_log_row_by_its_episodes():
    # metrics.csv rows as csv.DictReader reads them: cumulative episodes, each row's success
    # rate over the episodes since the row before; a validation-only row carries neither
    table = [
        {"step": "5000", "train/episodes": "10", "train/success_rate": "0.1"},  # 1 of 10
        {"step": "10000", "train/episodes": "30", "train/success_rate": "0.5"},  # 10 of 20
        {"step": "10000", "train/episodes": "", "train/success_rate": "", "eval/x": "1"},
        {"step": "15000", "train/episodes": "40", "train/success_rate": "0.0"},  # 0 of 10
    ]
    assert common.training_success_share(table) == pytest.approx(11 / 40)
    # the plain mean of the rows' rates (0.2) is not the share of episodes
    assert common.training_success_share(table) != pytest.approx(0.2)
    no_rate = [{"step": "5000", "train/episodes": "10", "train/success_rate": ""}]
    assert common.training_success_share(no_rate) is None
