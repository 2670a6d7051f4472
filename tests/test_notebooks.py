"""The teaching notebooks run from top to bottom (their own asserts check the numbers)."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "docs" / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_executes(path):
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    # a reader must not see warnings they did not cause (issue 14): none on stderr
    for index, cell in enumerate(nb.cells):
        for output in cell.get("outputs", []):
            text = output.get("text", "") if output.get("name") == "stderr" else ""
            assert "Warning" not in text, f"cell {index} of {path.name} warns: {text[:300]}"


def test_there_are_notebooks():
    assert NOTEBOOKS, "docs/notebooks/*.ipynb not found"
