"""The teaching notebooks run from top to bottom (their own asserts check the numbers)."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "docs" / "notebooks").glob("*.ipynb"))
#: Notebooks whose execution is left to ``-m slow``: 08 (110 s serial) spends most of it on three parametric
#: margins, the first of which is the real-parameter row of ``lmirobust demo`` call for call (CI runs the
#: demo); tests/test_uncertain.py checks the routine against brute force on 10 plants.  Its stored outputs
#: are still checked below.
EXECUTED_ONLY_WITH_SLOW = {"08-real-parameters.ipynb"}


def _marked(path):
    return pytest.param(path, marks=pytest.mark.slow) if path.name in EXECUTED_ONLY_WITH_SLOW else path


@pytest.mark.parametrize("path", [_marked(p) for p in NOTEBOOKS], ids=[p.name for p in NOTEBOOKS])
def test_notebook_executes(path):
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    # a reader must not see warnings they did not cause (issue 14): none on stderr
    for index, cell in enumerate(nb.cells):
        for output in cell.get("outputs", []):
            text = output.get("text", "") if output.get("name") == "stderr" else ""
            assert "Warning" not in text, f"cell {index} of {path.name} warns: {text[:300]}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_stored_outputs_come_from_one_clean_run(path):
    """The site shows the stored outputs: one top-to-bottom run, nothing of the build machine, no warnings.

    Refresh them with ``python docs/refresh_notebooks.py``.
    """
    nb = nbformat.read(path, as_version=4)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    assert [cell.execution_count for cell in code] == list(range(1, len(code) + 1))
    for cell in code:
        for output in cell.outputs:
            text = output.get("text", "") + str(output.get("data", {}).get("text/plain", ""))
            assert output.get("name") != "stderr", text[:300]
            for fragment in ("/work/", "/home/", "site-packages", "<matplotlib."):
                assert fragment not in text, f"{path.name}: {fragment!r} in a stored output: {text[:300]}"


def test_there_are_notebooks():
    assert NOTEBOOKS, "docs/notebooks/*.ipynb not found"
