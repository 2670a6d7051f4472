"""Execute every notebook of the user guide top to bottom and store the fresh outputs.

Run from the repository root after a change that alters printed numbers or figures:

    python docs/refresh_notebooks.py

The tests execute the notebooks too (``tests/test_notebooks.py``) and check that the stored
outputs were produced by one clean run; the Sphinx site shows the stored outputs.
"""

import os
from pathlib import Path

import nbformat
from nbclient import NotebookClient

FOLDER = Path(__file__).resolve().parent / "notebooks"


def refresh(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    for cell in nb.cells:                      # no timing metadata: a refresh changes only what the code printed
        cell.get("metadata", {}).pop("execution", None)
    nbformat.write(nb, path)


if __name__ == "__main__":
    os.environ["LMIROBUST_PROGRESS"] = "0"          # the kernel inherits it: no progress bars in stored outputs
    for notebook in sorted(FOLDER.glob("*.ipynb")):
        print(f"executing {notebook.name}")
        refresh(notebook)
