"""Shared fixtures: every test runs in its own folder, W&B stays quiet and offline."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ.setdefault("WANDB_SILENT", "true")
os.environ.setdefault("MUJOCO_GL", "osmesa")
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run inside a fresh folder (so runs/ and wandb/ land there)."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def rlpipe(*args: str, cwd: Path, timeout: float = 600, env: dict | None = None):
    """Run the real `rlpipe` console script in a subprocess."""
    exe = Path(sys.executable).with_name("rlpipe")
    full_env = {**os.environ, **(env or {})}
    return subprocess.run(
        [str(exe), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=full_env
    )


def cli(*args: str) -> int:
    """Run the CLI in-process (fast); returns its exit code."""
    from rlpipe.cli import main

    return main(list(args))
