"""What a user installs: a wheel built from the repository carries every config, search space
and shipped policy, and runs from a fresh venv; the shipped lander_dqn policy answers to its
name in `rlpipe eval` and `rlpipe export`, without writing into the package."""

from __future__ import annotations

import json
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

from conftest import REPO

SHIPPED = REPO / "policies" / "lander_dqn"


def test_the_shipped_policy_is_a_run_that_met_its_goal_with_the_command_that_trained_it():
    summary = json.loads((SHIPPED / "summary.json").read_text())
    assert summary["eval/episodes"] == 1000 and "goal/frames" in summary
    assert summary["eval/success_rate"] >= 0.97 and summary["eval/mean_return"] >= 250
    (checkpoint,) = (SHIPPED / "checkpoints").iterdir()  # the delivered one only
    assert checkpoint.name.startswith("confirmed_") and checkpoint.stat().st_size < 1_000_000
    assert "rlpipe train experiment=lander_dqn" in (SHIPPED / "TRAINED.md").read_text()


def test_the_shipped_policy_answers_to_its_name(in_tmp, capsys):
    from rlpipe.cli import main

    before = sorted(p.name for p in SHIPPED.rglob("*"))
    assert main(["eval", "lander_dqn", "episodes=100", "video=0"]) == 0
    out = capsys.readouterr().out
    assert "copied to runs/pretrained/lander_dqn" in out
    landed = float(
        next(ln for ln in out.splitlines() if ln.startswith("eval/success_rate ")).split()[1]
    )
    assert landed >= 0.9  # the same 100 test episodes every time: 98% of 1000 on its summary
    assert main(["export", "lander_dqn", "format=torchscript"]) == 0
    assert (in_tmp / "runs/pretrained/lander_dqn/export/policy.pt").is_file()
    assert sorted(p.name for p in SHIPPED.rglob("*")) == before  # nothing written into it
    assert main(["eval", "no_such_policy"]) == 2
    assert "or a shipped policy: lander_dqn" in capsys.readouterr().err


def test_a_wheel_of_the_repository_installs_and_runs_in_a_fresh_venv(tmp_path):
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(tmp_path / "dist"), str(REPO)],
        check=True, capture_output=True, cwd=tmp_path,
    )  # fmt: skip
    (wheel,) = (tmp_path / "dist").glob("rlpipe-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for folder in ("algo", "env", "experiment", "tune"):
        shipped = {p.name for p in (REPO / "configs" / folder).glob("*.yaml")}
        assert {Path(n).name for n in names if f"rlpipe/configs/{folder}/" in n} == shipped
    assert any(n.startswith("rlpipe/policies/lander_dqn/checkpoints/") for n in names)
    fresh = tmp_path / "venv"
    venv.EnvBuilder(with_pip=False).create(fresh)
    site = next((fresh / "lib").glob("python*/site-packages"))
    # rlpipe's dependencies from this venv's site-packages (a plain path: its .pth files, the
    # editable rlpipe among them, are not read), rlpipe itself from the wheel
    (site / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(fresh / "bin/python"), "install", "-q",
         "--no-deps", str(wheel)],
        check=True, capture_output=True,
    )  # fmt: skip
    where = subprocess.run(
        [str(fresh / "bin/python"), "-c", "import rlpipe; print(rlpipe.__file__)"],
        capture_output=True, text=True, check=True, cwd=tmp_path,
    ).stdout  # fmt: skip
    assert where.startswith(str(site)), where
    listed = subprocess.run(
        [str(fresh / "bin/rlpipe"), "list"], capture_output=True, text=True, cwd=tmp_path
    )
    assert listed.returncode == 0, listed.stderr
    assert "lander_dqn" in listed.stdout and "trained policies" in listed.stdout
