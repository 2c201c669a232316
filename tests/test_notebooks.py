"""The analysis notebooks: committed with the outputs `make notebooks` gave them on real runs (a
reader sees the figures without running anything), and each runs top to bottom with nbclient (as
a user's Jupyter would) in a fresh folder on its own small runs. A kernel is a fresh one
forked from a server that has imported rlpipe (tests/launch.py), so that it does not pay
torch's imports again, except where the notebook's own import order is part of what it shows
(FRESH_KERNEL: a new Python, as Jupyter starts it)."""

from __future__ import annotations

import importlib.util
import os

import launch
import nbformat
import pytest
from jupyter_client.manager import AsyncKernelManager
from nbclient import NotebookClient

from conftest import REPO
from rlpipe.run.video import renderer_problem

_spec = importlib.util.spec_from_file_location("notebooks_execute", REPO / "notebooks/execute.py")
_execute = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_execute)
TRAINED = _execute.TRAINED
"""notebook -> {parameter: (experiment, overrides)}: the runs `make notebooks` shows it on."""

SMALLEST = {
    # notebook -> a cell run after its parameters cell: the smallest runs that still draw every
    # figure (the notebook's own small runs are sized to show something a reader can look at)
    "03_walker_policy_iteration_vs_gradients": """RUN = [*RUN, "collector.total_frames=3000"]""",
    "04_lander_dqn_analysis": """SMALL_RUN = [*SMALL_RUN, "collector.total_frames=1000",
    "collector.init_random_frames=500", "eval.every_frames=500", "eval.episodes=2",
    "eval.test_episodes=2", "eval.confirm_episodes=2", "eval.num_envs=2"]
EPISODES = 5""",
    "05_paper_reproduction": """SMALL_RUN = [*SMALL_RUN, "collector.total_frames=1000",
    "eval.every_frames=500", "eval.episodes=2", "eval.test_episodes=2",
    "eval.confirm_episodes=2", "eval.num_envs=2"]
EPISODES = 5""",
    "06_walker_physics": """QUICK = {
    "walker_mujoco_policy_iteration": ["env.model_frames=800"],
    "walker_mujoco_reinforce": ["collector.total_frames=800", "env.model_frames=800"],
    "walker_mujoco_ppo": ["collector.total_frames=2048", "algo.epochs=2"],
    "walker_mujoco_ppo_continuous": ["collector.total_frames=2048", "algo.epochs=2"],
}
RUN = [*RUN, "eval.episodes=5", "eval.test_episodes=5", "eval.confirm_episodes=5",
       "eval.num_envs=5"]
EPISODES = 5""",
}
"""What the test runs each notebook on, where its own parameters are more than it needs."""

FRESH_KERNEL = {"06_walker_physics"}
"""Notebooks run on a kernel in a new Python: 06 imports rlpipe before TorchRL and MuJoCo on
purpose (MUJOCO_GL is read once, when MuJoCo is first imported)."""

NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
EXPECTED = [
    "01_bellman_mars_rover",
    "02_gridworld_dynamic_programming",
    "03_walker_policy_iteration_vs_gradients",
    "04_lander_dqn_analysis",
    "05_paper_reproduction",
    "06_walker_physics",
]


def test_the_analysis_notebooks_are_there_and_in_the_docs():
    """Each notebook is listed where the README sends its reader (docs/usage.md)."""
    names = [path.stem for path in NOTEBOOKS]
    assert set(EXPECTED) <= set(names), names
    assert "docs/usage.md" in (REPO / "README.md").read_text()
    usage = (REPO / "docs" / "usage.md").read_text()
    for name in names:
        assert f"notebooks/{name}.ipynb" in usage, name


def figures(notebook) -> list[dict]:
    outputs = [out for cell in notebook.cells for out in cell.get("outputs", [])]
    return [out for out in outputs if "image/png" in out.get("data", {})]


ADDED = ("injected-parameters", "test-parameters")
"""Tags of the cells added to a notebook's own: by `make notebooks`, by the test (SMALLEST)."""


def figures_per_cell(notebook) -> list[int]:
    """The figures each of the notebook's own code cells drew."""
    own = [
        cell
        for cell in notebook.cells
        if cell.cell_type == "code" and not set(ADDED) & set(cell.metadata.get("tags", []))
    ]
    return [sum("image/png" in out.get("data", {}) for out in cell.outputs) for cell in own]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_committed_executed_and_takes_parameters(path):
    """Executed by `make notebooks`: every code cell ran, in order, without an error, and the
    figures are there; one cell takes the parameters, and the runs `make notebooks` handed in
    are named in the cell it injected after it."""
    notebook = nbformat.read(path, as_version=4)
    nbformat.validate(notebook)
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    counts = [cell.execution_count for cell in code]
    assert None not in counts, f"cells not executed: run `make notebooks` ({counts})"
    assert counts == sorted(counts), "cells executed out of order"
    errors = [out for cell in code for out in cell.outputs if out.output_type == "error"]
    assert not errors, errors[0].get("ename")
    assert figures(notebook), "no figure in the committed outputs"
    tagged = [cell for cell in code if "parameters" in cell.metadata.get("tags", [])]
    assert len(tagged) == 1, "one cell tagged 'parameters' (papermill's convention)"
    injected = [cell for cell in code if "injected-parameters" in cell.metadata.get("tags", [])]
    runs = TRAINED.get(path.stem, {})
    if runs:
        assert len(injected) == 1, "the runs make notebooks trained are injected after parameters"
        for parameter, (experiment, _) in runs.items():
            assert f'{parameter} = "runs/notebooks/{experiment}"' in injected[0].source
    else:
        assert not injected


class ForkedKernelManager(AsyncKernelManager):
    """jupyter_client's kernel manager, with the kernel process started by tests/launch.py (the
    documented override: "launch kernel subprocesses differently"); everything else, the
    connection, the messages, the shutdown and the kill, is jupyter_client's own."""

    async def _async_launch_kernel(self, kernel_cmd: list[str], **kw) -> None:
        cwd = kw.get("cwd") or os.getcwd()
        provisioner = self.provisioner
        provisioner.process = launch.kernel(kernel_cmd, cwd, kw.get("env") or dict(os.environ))
        provisioner.pid = provisioner.pgid = provisioner.process.pid  # its own session
        provisioner.cwd = cwd
        self._reconcile_connection_info(provisioner.connection_info)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_top_to_bottom(path, tmp_path):
    notebook = nbformat.read(path, as_version=4)
    notebook.cells = [  # the runs of `make notebooks` are not in the repository: its own runs
        cell
        for cell in notebook.cells
        if "injected-parameters" not in cell.metadata.get("tags", [])
    ]
    if path.stem in SMALLEST:
        where = next(
            i for i, c in enumerate(notebook.cells) if "parameters" in c.metadata.get("tags", [])
        )
        cell = nbformat.v4.new_code_cell(SMALLEST[path.stem], metadata={"tags": [ADDED[1]]})
        notebook.cells.insert(where + 1, cell)
    for cell in notebook.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    manager = AsyncKernelManager if path.stem in FRESH_KERNEL else ForkedKernelManager
    client = NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        kernel_manager_class=manager,
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError, with the cell and its traceback, on failure
    assert figures(notebook), "the notebook drew nothing"
    if renderer_problem() is None:  # else the frame strips are a line saying why
        committed = nbformat.read(path, as_version=4)
        assert figures_per_cell(notebook) == figures_per_cell(committed), "a figure is missing"
