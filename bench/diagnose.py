"""A run's own record, read for a diagnosis: from a run folder (`rlpipe train ... run_dir=DIR`),
the validation curve of the greedy policy beside what the training side logged at the same
frames (the sampled policy's returns, the policy's entropy or the actions' spread, Q-values,
exploration, the gradient norm, the learning rate), and what the delivered policy did on its
test episodes, as a results.md section. Nothing is trained here: the figures are the run's.

    .venv/bin/python -m bench.diagnose RUN_DIR [--rows 16] [--section NAME] [--note TEXT]
        [--no-write]
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

from bench.common import markdown_table, write_section

COLUMNS = {
    "eval/mean_return": "greedy return (validation)",
    "eval/success_rate": "greedy success",
    "eval/mean_length": "greedy episode length",
    "train/return_last_100": "sampled return (last 100 training episodes)",
    "train/success_rate": "sampled success",
    "train/entropy": "policy entropy",
    "train/action_entropy": "entropy of the actions taken",
    "train/action_top_share": "share of the commonest action",
    "train/q_max": "mean max Q",
    "train/epsilon": "epsilon",
    "loss/td": "TD loss",
    "loss/value": "value loss",
    "train/grad_norm": "gradient norm",
    "train/lr": "learning rate",
}
"""The columns a diagnosis reads, those the run logged (metrics.csv's names: their heading)."""

PERCENT = {"eval/success_rate", "train/success_rate", "train/action_top_share"}


def curve(table: list[dict[str, str]]) -> list[dict[str, float]]:
    """One row per validation: its eval/* figures and the latest training figures logged at or
    before its frame (the training side logs every logger.every_frames)."""
    rows, latest = [], {}
    for row in table:
        values = {k: float(v) for k, v in row.items() if v not in ("", None) and k in COLUMNS}
        latest |= {k: v for k, v in values.items() if not k.startswith("eval/")}
        if "eval/mean_return" in values:  # the last one shares its row with final/*
            rows.append({"step": float(row["step"]), **latest, **values})
    return rows


def spread(rows: list, count: int) -> list:
    """At most ``count`` of ``rows``, evenly spaced, the first and the last kept."""
    if len(rows) <= count:
        return rows
    picks = sorted({round(i * (len(rows) - 1) / (count - 1)) for i in range(count)})
    return [rows[i] for i in picks]


def cell(key: str, value: float | None) -> str:
    if value is None:
        return "-"
    if key in PERCENT:
        return f"{value:.1%}"
    if key == "train/lr":
        return f"{value:.2g}"
    return f"{value:.3g}" if abs(value) < 10 else f"{value:,.1f}"


def section_body(folder: Path, count: int, note: str) -> str:
    run = json.loads((folder / "run.json").read_text())
    if not (folder / "summary.json").is_file():
        raise SystemExit(f"{folder}: no summary.json; allowed: a run that finished")
    summary = json.loads((folder / "summary.json").read_text())
    with open(folder / "metrics.csv", newline="") as handle:
        rows = curve(list(csv.DictReader(handle)))
    if not rows:
        raise SystemExit(f"{folder}/metrics.csv: no validation rows; allowed: a trained run")
    keys = [k for k in COLUMNS if any(k in r for r in rows)]
    table = markdown_table(
        ["frames", *(COLUMNS[k] for k in keys)],
        [[f"{r['step']:,.0f}", *(cell(k, r.get(k)) for k in keys)] for r in spread(rows, count)],
    )
    delivered = ", ".join(
        f"{label} {cell(key, summary[key])}"
        for key, label in (
            ("eval/mean_return", "test mean return"),
            ("eval/success_rate", "test success"),
            ("eval/mean_length", "mean episode length"),
        )
        if key in summary
    )
    command = " ".join(["rlpipe train", *_overrides(run)])
    frames = summary.get("train/frames", rows[-1]["step"])
    return "\n\n".join(
        [
            f"The record of `{command}` ({frames:,.0f} frames): each validation of the greedy "
            "policy beside the training side's latest figures at that frame (metrics.csv). "
            f"Delivered policy ({summary.get('delivered/kind', 'delivered')}) on "
            f"{summary.get('eval/episodes', '?')} test episodes: {delivered}. {note}".rstrip(),
            table,
        ]
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--rows", type=int, default=16, help="validation rows shown, at most")
    parser.add_argument("--section", default=None, help="default: diagnose_EXPERIMENT_seedS")
    parser.add_argument("--note", default="", help="a sentence the section adds (the reading)")
    parser.add_argument(
        "--no-write", action="store_true", help="print the section, leave results.md as it is"
    )
    args = parser.parse_args(argv)
    if not (args.run_dir / "run.json").is_file():
        raise SystemExit(f"{args.run_dir}: not a run folder; allowed: a folder rlpipe train made")
    body = section_body(args.run_dir, max(args.rows, 2), args.note)
    print(body)
    if not args.no_write:
        run = json.loads((args.run_dir / "run.json").read_text())
        seed = next((o.split("=", 1)[1] for o in run["overrides"] if o.startswith("seed=")), "0")
        name = args.section or f"diagnose_{run['experiment']}_seed{seed}"
        made = " ".join([".venv/bin/rlpipe train", *_overrides(run), "run_dir=RUN_DIR"])
        command = f".venv/bin/python -m bench.diagnose RUN_DIR (RUN_DIR: `{made}`)"
        write_section(name, body, command=command)


def _overrides(run: dict) -> list[str]:
    """The run's command-line overrides (run.json), its run_dir left out."""
    return [o for o in run["overrides"] if not o.startswith("run_dir")]


if __name__ == "__main__":
    main()
