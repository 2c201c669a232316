"""`make notebooks`: execute every notebook against real runs and keep its outputs, so that a
reader of the repository sees the figures without running anything.

The runs each notebook reads are trained first with the real `rlpipe` command, into
``runs/notebooks/<name>`` (a finished run there is reused; ``--retrain`` trains it again), and
handed to the notebook through a cell injected after its ``parameters`` cell (papermill's
convention, tagged ``injected-parameters``). Each notebook then runs top to bottom with nbclient
from the repository's root and is written back in place, outputs included.

    python notebooks/execute.py [--retrain] [NAME ...]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

REPO = Path(__file__).resolve().parents[1]
RUNS = Path("runs/notebooks")
QUIET = ["logger.wandb.mode=offline", "logger.progress=never"]
TRAINED = {
    # notebook -> {parameter: (experiment, overrides)}: the real runs it is shown on
    "03_walker_policy_iteration_vs_gradients": {"RUN_DIR": ("walker_reinforce", [])},
    "04_lander_dqn_analysis": {"RUN_DIR": ("lander_dqn", [])},
    "05_paper_reproduction": {
        "PAPER_RUN": ("paper_direct_landing", []),
        "TUNED_RUN": ("paper_direct_landing_tuned", []),
    },
    "06_walker_physics": {
        "PI_RUN": ("walker_mujoco_policy_iteration", []),
        "REINFORCE_RUN": ("walker_mujoco_reinforce", []),
        "PPO_RUN": ("walker_mujoco_ppo", []),
        "PPO_CONTINUOUS_RUN": ("walker_mujoco_ppo_continuous", []),
    },
}
"""The runs of the notebooks that read runs (the others compute everything themselves)."""
CELL_TIMEOUT_S = 1800


def trained(experiment: str, overrides: list[str], retrain: bool) -> str:
    """The folder of a finished run of ``experiment`` (trained here unless one is there)."""
    folder = RUNS / experiment
    if (REPO / folder / "summary.json").exists() and not retrain:
        return str(folder)
    if (REPO / folder).exists():
        subprocess.run(["rm", "-rf", str(REPO / folder)], check=True)
    command = [
        str(Path(sys.executable).with_name("rlpipe")),
        "train",
        f"experiment={experiment}",
        f"run_dir={folder}",
        *QUIET,
        *overrides,
    ]
    print(f"[notebooks] {' '.join(command[1:])}", flush=True)
    subprocess.run(command, cwd=REPO, check=True)
    return str(folder)


def execute(path: Path, parameters: dict[str, object]) -> None:
    notebook = nbformat.read(path, as_version=4)
    notebook.cells = [
        c for c in notebook.cells if "injected-parameters" not in c.metadata.get("tags", [])
    ]
    if parameters:
        where = next(
            i
            for i, cell in enumerate(notebook.cells)
            if "parameters" in cell.metadata.get("tags", [])
        )
        source = "# Parameters injected by `make notebooks` (notebooks/execute.py)\n" + "\n".join(
            f"{name} = {json.dumps(value)}" for name, value in parameters.items()
        )
        cell = nbformat.v4.new_code_cell(source, metadata={"tags": ["injected-parameters"]})
        notebook.cells.insert(where + 1, cell)
    client = NotebookClient(
        notebook,
        timeout=CELL_TIMEOUT_S,
        kernel_name="python3",
        resources={"metadata": {"path": str(REPO)}},
    )
    client.execute()
    for cell in notebook.cells:  # ids stable across executions: smaller diffs
        cell.metadata.pop("execution", None)
    nbformat.write(notebook, path)


def main() -> None:
    names = sorted(p.stem for p in (REPO / "notebooks").glob("*.ipynb"))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("only", nargs="*", metavar="NAME", help="only these: " + ", ".join(names))
    parser.add_argument("--retrain", action="store_true", help="train the runs again")
    args = parser.parse_args()
    unknown = sorted(set(args.only) - set(names))
    if unknown:
        parser.error(f"unknown notebook {', '.join(unknown)}; allowed: {', '.join(names)}")
    for name in args.only or names:
        start = time.perf_counter()
        runs = {
            parameter: trained(experiment, overrides, args.retrain)
            for parameter, (experiment, overrides) in TRAINED.get(name, {}).items()
        }
        execute(REPO / "notebooks" / f"{name}.ipynb", runs)
        print(f"[notebooks] {name}: {time.perf_counter() - start:.0f} s", flush=True)


if __name__ == "__main__":
    main()
