"""The analysis notebooks run top to bottom with nbclient (as a user's Jupyter would), each in a
fresh folder, and are committed without outputs."""

from __future__ import annotations

import nbformat
import pytest
from nbclient import NotebookClient

from conftest import REPO

NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
EXPECTED = [
    "01_bellman_mars_rover",
    "02_gridworld_dynamic_programming",
    "03_walker_policy_iteration_vs_gradients",
    "04_lander_dqn_analysis",
    "05_paper_reproduction",
    "06_walker_physics",
]


def test_the_analysis_notebooks_are_there_and_in_the_readme():
    names = [path.stem for path in NOTEBOOKS]
    assert set(EXPECTED) <= set(names), names
    readme = (REPO / "README.md").read_text()
    for name in names:
        assert f"notebooks/{name}.ipynb" in readme, name


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_committed_without_outputs_and_takes_parameters(path):
    notebook = nbformat.read(path, as_version=4)
    nbformat.validate(notebook)
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    assert all(cell.outputs == [] and cell.execution_count is None for cell in code)
    tagged = [cell for cell in code if "parameters" in cell.metadata.get("tags", [])]
    assert len(tagged) == 1, "one cell tagged 'parameters' (papermill's convention)"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_top_to_bottom(path, tmp_path):
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError, with the cell and its traceback, on failure
    outputs = [out for cell in notebook.cells for out in cell.get("outputs", [])]
    figures = [out for out in outputs if "image/png" in out.get("data", {})]
    assert figures, "the notebook drew nothing"
