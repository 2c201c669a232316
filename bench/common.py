"""Shared helpers for the benchmark scripts: machine description and results.md sections."""

from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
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


ARCHIVE = "# Archive"
"""The heading under which results.md keeps sections that no record holds (figures of older code
or written by hand), each with its date; a rerun writes a fresh section above it and drops the
archived one."""


def write_section(name: str, body: str, command: str) -> None:
    """Replace (or add, above the archive) the section ``name`` of results.md with ``body``; an
    archived section of that name is dropped.

    The section records the machine, the date, the git revision and the command that reruns it.
    """
    stamp = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    section = (
        f"<!-- begin {name} -->\n## {name}\n\n"
        f"Measured {stamp} on {machine()} (git {git_revision()}). Rerun: `{command}`\n\n"
        f"{body.strip()}\n<!-- end {name} -->\n"
    )
    text = RESULTS.read_text() if RESULTS.exists() else HEADER
    archived = re.compile(
        rf"<!-- begin archive:{re.escape(name)} -->.*?<!-- end archive:{re.escape(name)} -->\n\n?",
        re.S,
    )
    text = archived.sub("", text)
    pattern = re.compile(
        rf"<!-- begin {re.escape(name)} -->.*?<!-- end {re.escape(name)} -->\n", re.S
    )
    if pattern.search(text):
        text = pattern.sub(lambda _: section, text)
    elif f"\n{ARCHIVE}\n" in text:
        head, tail = text.split(f"\n{ARCHIVE}\n", 1)
        text = f"{head.rstrip()}\n\n{section}\n{ARCHIVE}\n{tail}"
    else:
        text = text + "\n" + section
    tmp = RESULTS.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(RESULTS)
    from bench import records

    records.write_tables(name, command, markdown_tables(body))


def markdown_tables(body: str) -> list[dict]:
    """Every table of a section's markdown as {"header": [...], "rows": [[...], ...]} (cells as
    the section prints them)."""

    def cells(line: str) -> list[str]:
        return [c.strip() for c in line.strip().strip("|").split("|")]

    tables, lines = [], body.splitlines()
    for i, line in enumerate(lines):
        starts = line.startswith("|") and i + 1 < len(lines) and lines[i + 1].startswith("|---")
        if starts and (i == 0 or not lines[i - 1].startswith("|")):
            rows = []
            for row in lines[i + 2 :]:
                if not row.startswith("|"):
                    break
                rows.append(cells(row))
            tables.append({"header": cells(line), "rows": rows})
    return tables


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


def run_command(command: list[str]) -> None:
    """Run one benchmark run's command to its end, its output captured: the one place a
    benchmark starts a training run. Raises CalledProcessError (with the run's stdout and
    stderr as bytes) if it fails."""
    subprocess.run(command, check=True, capture_output=True)


def run_experiment(
    experiment: str, seed: int, extra: tuple[str, ...] = (), best_success: bool = False
) -> dict:
    """Train a preset through the real `rlpipe` command (W&B off); returns its summary.json,
    with the validation curve under "rows" (step, eval/*, time/*) and, with ``best_success``,
    the best validation success rate under "best/success_rate"."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        run_command(train_command(experiment, seed, folder, extra))
        summary = json.loads((folder / "summary.json").read_text())
        with open(folder / "metrics.csv", newline="") as handle:
            table = list(csv.DictReader(handle))
        summary["rows"] = [  # the validation rows
            {k: float(v) for k, v in row.items() if v and k.startswith(("step", "eval/", "time/"))}
            for row in table
            if row.get("eval/mean_return")
        ]
        share = training_success_share(table)
        if share is not None:
            summary["train/success_share"] = share
        if best_success:
            rates = [r["eval/success_rate"] for r in summary["rows"] if "eval/success_rate" in r]
            summary["best/success_rate"] = max(rates) if rates else float("nan")
        return summary


def training_success_share(table: list[dict]) -> float | None:
    """The share of all training episodes that succeeded, from a run's metrics.csv rows: each
    row's ``train/success_rate`` is over the episodes that ended since the row before, so the
    rows are weighted by their episodes (``train/episodes`` counts from the start); None
    without a success rate."""
    successes, before = 0.0, 0
    for row in table:
        if not row.get("train/episodes"):
            continue
        episodes = int(float(row["train/episodes"]))
        if row.get("train/success_rate"):
            successes += float(row["train/success_rate"]) * (episodes - before)
        before = episodes
    if before == 0 or not any(row.get("train/success_rate") for row in table):
        return None
    return successes / before


ROOT = Path(__file__).resolve().parent.parent
RUN_INPUTS = ("rlpipe", "configs", "envs", "pyproject.toml")
"""What decides a benchmark run's outcome: a stored run counts only while these are unchanged."""
NOT_RUN_INPUTS = (
    "configs/tune",
    "rlpipe/analysis/seeds.py",
    "rlpipe/analysis/groups.py",
    "rlpipe/analysis/plots.py",
)
"""Under RUN_INPUTS but read by no training run: `rlpipe tune`'s search spaces, and the
statistics and figures that reports draw over finished runs (a test checks that no training
module imports them)."""


def code_identity(paths=RUN_INPUTS) -> str:
    """A hash of the files under ``paths`` (relative to the repository), uncommitted changes
    included: two runs with the same identity ran the same code and presets."""
    digest = hashlib.sha256()
    for top in paths:
        top = ROOT / top
        files = [top] if top.is_file() else sorted(top.rglob("*"))
        for path in files:
            relative = path.relative_to(ROOT).as_posix()
            skipped = relative.startswith(NOT_RUN_INPUTS) or "__pycache__" in path.parts
            if path.is_file() and not skipped and path.suffix != ".pyc":
                digest.update(relative.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


class RunStore:
    """Each finished benchmark run as one JSON file (``bench/raw/SECTION/KEY.json``), so a bench
    that runs for hours (or over several sessions) loses at most the runs under way: a rerun
    reuses the runs already on disk, as long as they ran the same code (``code_identity`` of
    ``inputs``: a run of older code or presets is ignored and redone; ``fresh=True`` forgets
    them all; ``RLPIPE_BENCH_RAW`` puts the stores elsewhere). Processes sharing a store share
    its work: a run under way is claimed (``KEY.claim`` holds the process id) and another
    process skips it, so one process per core can work through the same list of runs and the
    last to finish reports them all."""

    def __init__(self, section: str, fresh: bool = False, inputs=RUN_INPUTS):
        raw = os.environ.get("RLPIPE_BENCH_RAW") or Path(__file__).with_name("raw")
        self.folder = Path(raw) / section
        self.code = code_identity(inputs)
        if fresh and self.folder.exists():
            for old in [*self.folder.glob("*.json"), *self.folder.glob("*.claim")]:
                old.unlink()
        self.folder.mkdir(parents=True, exist_ok=True)

    def path(self, key: str, suffix: str = ".json") -> Path:
        return self.folder / (re.sub(r"[^A-Za-z0-9_.-]+", "_", key) + suffix)

    def get(self, key: str) -> dict | None:
        """The stored run of ``key`` if it ran the current code, else None."""
        path = self.path(key)
        record = json.loads(path.read_text()) if path.exists() else None
        if record is not None and record.get("code") != self.code:
            print(f"[{self.folder.name}] {key}: stored run of other code, not used", flush=True)
            return None
        return record

    def _claim(self, key: str) -> bool:
        """Claim ``key`` for this process; False if a live process holds it."""
        claim = self.path(key, ".claim")
        try:
            with open(claim, "x") as handle:
                handle.write(str(os.getpid()))
            return True
        except FileExistsError:
            try:
                os.kill(int(claim.read_text() or 0), 0)
                return False  # its holder still runs
            except (ProcessLookupError, ValueError):
                claim.unlink(missing_ok=True)  # a crashed holder's claim
                return self._claim(key)

    def run(self, key: str, fn, *args) -> dict | None:
        """The stored record of ``key``; else, unless another process has claimed it (then
        None), ``fn(*args)`` stored with the load average before and after it (``load/before``,
        ``load/after``), the cores it could use (``cpus``) and the code it ran (``code``)."""
        record = self.get(key)
        if record is not None or not self._claim(key):
            return record
        try:
            before, start = os.getloadavg()[0], time.perf_counter()
            record = fn(*args)
            record = {**record, "load/before": before, "load/after": os.getloadavg()[0]}
            record["cpus"] = sorted(os.sched_getaffinity(0))  # the cores this run could use
            record["code"] = self.code
            tmp = self.path(key, ".json.tmp")
            tmp.write_text(json.dumps(record))
            tmp.replace(self.path(key))
            print(f"[{self.folder.name}] {key}: {time.perf_counter() - start:.0f} s", flush=True)
        finally:
            self.path(key, ".claim").unlink(missing_ok=True)
        return record

    def require(self, records: dict) -> dict:
        """``records`` ({key: record or None}) with each None read again (another process may
        have stored it since); ends the bench with one line if some are still not stored."""
        records = {key: record or self.get(key) for key, record in records.items()}
        if missing := [key for key, record in records.items() if record is None]:
            sys.exit(
                f"[{self.folder.name}] {len(missing)} run(s) not stored yet ({missing[0]!r}...): "
                "another process holds them, or they were not run for this code; rerun this "
                "command (after that process ends: stored runs are reused)"
            )
        return records

    def run_many(self, jobs: dict, workers: int = 1) -> dict:
        """``jobs``: {key: (fn, *args)}; runs those not stored, ``workers`` at a time (each a
        thread waiting on its own subprocess), and returns {key: record} once every one is
        stored. A run that fails stops the bench after the others end (theirs are kept); runs
        another process still holds end it with one line saying so."""
        with ThreadPoolExecutor(max_workers=workers) as pool:
            futures = {key: pool.submit(self.run, key, *job) for key, job in jobs.items()}
            for future in futures.values():
                future.exception()  # wait for all before raising the first failure
            records = {key: future.result() for key, future in futures.items()}
        return self.require(records)


def add_fresh_option(parser, section: str) -> None:
    parser.add_argument(
        "--fresh",
        action="store_true",
        help=f"forget the runs stored in bench/raw/{section} (else a rerun reuses the runs of "
        "the same code stored there)",
    )


def run_key(experiment: str, seed: int, extra=()) -> str:
    """A stored run's key: the preset, the seed and (hashed) its overrides."""
    key = f"{experiment}-seed{seed}"
    if extra:
        key += "-" + hashlib.sha256("\n".join(extra).encode()).hexdigest()[:10]
    return key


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
