"""Shared helpers for the benchmark scripts: machine description and results.md sections."""

from __future__ import annotations

import csv
import datetime as _dt
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

RESULTS = Path(__file__).with_name("results.md")
HEADER = "# rlpipe benchmark results\n\nEach section is rewritten by the script named in it.\n"


def machine() -> str:
    """One line describing this machine: CPU model, cores, memory, Python and torch versions."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem_gib = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    import torch

    return (
        f"{cpu}, {os.cpu_count()} cores, {mem_gib:.0f} GiB, Python {platform.python_version()}, "
        f"torch {torch.__version__}"
    )


def git_revision() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        )
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def write_section(name: str, body: str, command: str) -> None:
    """Replace (or append) the section ``name`` of results.md with ``body``.

    The section records the machine, the date, the git revision and the command that reruns it.
    """
    stamp = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    section = (
        f"<!-- begin {name} -->\n## {name}\n\n"
        f"Measured {stamp} on {machine()} (git {git_revision()}). Rerun: `{command}`\n\n"
        f"{body.strip()}\n<!-- end {name} -->\n"
    )
    text = RESULTS.read_text() if RESULTS.exists() else HEADER
    pattern = re.compile(
        rf"<!-- begin {re.escape(name)} -->.*?<!-- end {re.escape(name)} -->\n", re.S
    )
    text = pattern.sub(lambda _: section, text) if pattern.search(text) else text + "\n" + section
    tmp = RESULTS.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(RESULTS)


def markdown_table(header: list[str], rows: list[list[object]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def train_command(experiment: str, seed: int, folder: Path, extra=()) -> list[str]:
    """The real `rlpipe train` command line of one benchmark run (W&B off, no progress bar)."""
    return [
        str(Path(sys.executable).with_name("rlpipe")),
        "train",
        f"experiment={experiment}",
        f"seed={seed}",
        f"run_dir={folder}",
        "logger.wandb.mode=disabled",
        "logger.progress=never",
        *extra,
    ]


def run_experiment(
    experiment: str, seed: int, extra: tuple[str, ...] = (), best_success: bool = False
) -> dict:
    """Train a preset through the real `rlpipe` command (W&B off); returns its summary.json,
    with the validation curve under "rows" (step, eval/*, time/*) and, with ``best_success``,
    the best validation success rate under "best/success_rate"."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        subprocess.run(
            train_command(experiment, seed, folder, extra), check=True, capture_output=True
        )
        summary = json.loads((folder / "summary.json").read_text())
        with open(folder / "metrics.csv", newline="") as handle:  # the validation rows
            summary["rows"] = [
                {
                    k: float(v)
                    for k, v in row.items()
                    if v and k.startswith(("step", "eval/", "time/"))
                }
                for row in csv.DictReader(handle)
                if row.get("eval/mean_return")
            ]
        if best_success:
            rates = [r["eval/success_rate"] for r in summary["rows"] if "eval/success_rate" in r]
            summary["best/success_rate"] = max(rates) if rates else float("nan")
        return summary


def add_override_option(parser, example: str) -> None:
    """``--override NAME:KEY=VALUE`` (repeatable): an override for one preset's runs."""
    parser.add_argument(
        "--override",
        action="append",
        default=[],
        metavar="NAME:KEY=VALUE",
        help=f"an override for one preset's runs, e.g. {example} (shorter budgets: the "
        "section says which were used)",
    )


def parse_overrides(items: list[str], names: tuple[str, ...] | list[str]) -> dict[str, list[str]]:
    """``--override`` items (NAME:KEY=VALUE) as each preset's list of KEY=VALUE overrides;
    exits with a message on a malformed item or an unknown NAME."""
    extra: dict[str, list[str]] = {name: [] for name in names}
    for item in items:
        name, sep, override = item.partition(":")
        if name not in extra or not sep or "=" not in override:
            allowed = ", ".join(names)
            sys.exit(f"--override {item!r}: expected NAME:KEY=VALUE with NAME one of {allowed}")
        extra[name].append(override)
    return extra


def describe_overrides(extra: dict[str, list[str]]) -> str:
    """The runs' budgets in a section's words: the presets' own, and which were overridden."""
    overrides = [f"`{name}`: `{' '.join(o)}`" for name, o in extra.items() if o]
    return "the presets' own budgets" + (
        "; overridden: " + ", ".join(overrides) if overrides else " (no overrides)"
    )
