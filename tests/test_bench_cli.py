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


def test_the_results_tables_are_those_the_records_give():
    """README.md's and bench/results.md's results tables are what `bench.summary` writes from
    bench/records/ (figures are generated, never copied by hand)."""
    from bench import summary

    assert summary.main(["--check"]) == 0


def _run(seed, success, mean, wall_s=60.0, **more):
    return {"seed": seed, "eval/success_rate": success, "eval/mean_return": mean,
            "bench/wall_s": wall_s, **more}  # fmt: skip


def test_a_record_merges_by_experiment_and_the_summary_judges_every_seed(tmp_path, monkeypatch):
    from bench import records, summary

    monkeypatch.setattr(records, "FOLDER", tmp_path)
    goal = {"success": 0.97, "return": 250.0, "minutes": 4.0}
    good = [_run(s, 0.99, 270.0) for s in range(3)]
    records.write("dqn_goals", "cmd one", [records.group("lander_dqn", good, goal)])
    records.write(
        "dqn_goals",
        "cmd two",
        [records.group("paper_stable_control_tuned", [_run(0, 1.0, 90.0)], {"success": 0.97})],
    )
    stored = records.read(records.path("dqn_goals"))
    assert [g["experiment"] for g in stored["groups"]] == [
        "lander_dqn",
        "paper_stable_control_tuned",
    ]
    assert [g["command"] for g in stored["groups"]] == ["cmd one", "cmd two"]

    def glance(experiment):
        line = next(x for x in summary.table("", tmp_path).splitlines() if f"`{experiment}`" in x)
        return [cell.strip() for cell in line.strip("|").split("|")]

    row = glance("lander_dqn")
    assert row[2] == "3 of 3" and row[4] == "1.0 min" and row[-1] == "met"
    # one seed below the bar: NOT met, and the seed count says so
    bad = [*good[:2], _run(2, 0.95, 270.0)]
    records.write("dqn_goals", "cmd three", [records.group("lander_dqn", bad, goal)])
    row = glance("lander_dqn")
    assert row[2] == "2 of 3" and row[-1] == "NOT met"
    # every seed meets, but the median run is over the time goal: NOT met
    slow = [_run(s, 0.99, 270.0, wall_s=300.0) for s in range(3)]
    records.write("dqn_goals", "cmd four", [records.group("lander_dqn", slow, goal)])
    row = glance("lander_dqn")
    assert row[2] == "3 of 3" and row[4] == "5.0 min" and row[-1] == "NOT met"
    assert glance("lander_ppo")[2] == "no record"


def test_goal_kinds():
    from bench.records import meets

    assert meets({"eval/mean_return": 231.0, "reference/policy_iteration_return": 240.0},
                 {"fraction": 0.95})  # fmt: skip
    assert not meets({"eval/mean_return": 227.0, "reference/policy_iteration_return": 240.0},
                     {"fraction": 0.95})  # fmt: skip
    assert meets({"eval/mean_return": 150.0, "solved/episodes": 600}, {"solved": True})
    assert not meets({"eval/mean_return": 150.0}, {"solved": True})
    assert not meets({"eval/mean_return": 999.0, "bench/meets": False}, {"return": 1.0})


def test_a_stale_table_or_a_broken_record_fails_the_check(tmp_path, monkeypatch, capsys):
    from bench import summary

    for name in ("README", "RESULTS"):
        copy = tmp_path / f"{name}.md"
        copy.write_text(getattr(summary, name).read_text())
        monkeypatch.setattr(summary, name, copy)
    assert summary.main(["--check"]) == 0
    readme = summary.README.read_text()
    summary.README.write_text(readme.replace(" met |", " met! |", 1))
    assert summary.main(["--check"]) == 1
    assert "README.md differs from the records" in capsys.readouterr().err
    assert summary.main([]) == 0 and summary.main(["--check"]) == 0  # rewritten
    monkeypatch.setattr(summary.records, "FOLDER", tmp_path / "records")
    (tmp_path / "records").mkdir()
    (tmp_path / "records" / "lab.json").write_text('{"format": 1}')
    assert summary.main(["--check"]) == 2
    assert "not a benchmark record" in capsys.readouterr().err


def test_a_rerun_replaces_its_section_and_drops_its_archived_one(tmp_path, monkeypatch):
    from bench import common, records

    results = tmp_path / "results.md"
    results.write_text(
        common.HEADER + "\n<!-- begin live -->\n## live\n\nold\n<!-- end live -->\n\n"
        f"{common.ARCHIVE}\n\n<!-- begin archive:gone -->\n## gone\n\nolder\n"
        "<!-- end archive:gone -->\n"
    )
    monkeypatch.setattr(common, "RESULTS", results)
    monkeypatch.setattr(records, "FOLDER", tmp_path / "records")
    common.write_section("live", "new\n\n| a | b |\n|---|---|\n| 1 | 2 |\n", command="cmd")
    common.write_section("gone", "fresh", command="cmd")
    text = results.read_text()
    assert "old\n" not in text and "older" not in text and "archive:gone" not in text
    live, gone, archive = (text.index(s) for s in ("## live", "## gone", common.ARCHIVE))
    assert live < gone < archive  # the fresh section above the archive
    stored = records.read(records.path("live"))  # its figures as JSON too
    assert stored["tables"] == [{"header": ["a", "b"], "rows": [["1", "2"]]}]
    assert stored["command"] == "cmd" and stored["groups"] == []


def test_a_diagnosis_shows_the_runs_own_validations_and_training_figures(tmp_path):
    """bench.diagnose reads a real run folder: one row per validation, its greedy return the
    metrics.csv value at that frame, the training figures the latest logged at or before it;
    a folder that is no finished run is refused with one line."""
    import csv

    from bench import diagnose
    from conftest import cli

    folder = tmp_path / "run"
    assert cli("train", "experiment=walker_reinforce", f"run_dir={folder}",
               "logger.wandb.mode=disabled", "collector.total_frames=3000",
               "eval.every_frames=1000", "eval.stop_at_goal=false") == 0  # fmt: skip
    with open(folder / "metrics.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    validations = [r for r in table if r.get("eval/mean_return")]
    rows = diagnose.curve(table)
    assert [r["step"] for r in rows] == [float(r["step"]) for r in validations]
    assert [r["eval/mean_return"] for r in rows] == [
        float(r["eval/mean_return"]) for r in validations
    ]
    assert all("train/entropy" in r for r in rows)
    body = diagnose.section_body(folder, 2, "A reading.")
    assert body.count("\n| ") == 3 and "A reading." in body  # header and 2 rows (first, last)
    with pytest.raises(SystemExit, match="no summary.json"):
        (folder / "summary.json").unlink()
        diagnose.section_body(folder, 2, "")
