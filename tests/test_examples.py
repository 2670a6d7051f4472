"""Every example script runs as printed, without a warning the reader did not cause (issue 14 items 1–2)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs_quietly(path):
    out = subprocess.run([sys.executable, "-W", "error::lmirobust.exceptions.LmiRobustWarning", str(path)],
                         capture_output=True, text=True, timeout=600, cwd=path.parent,
                         env={**os.environ, "MPLBACKEND": "Agg", "LMIROBUST_PROGRESS": "0"})
    assert out.returncode == 0, out.stderr[-2000:]
    assert "Warning" not in out.stderr, out.stderr[-2000:]
    assert out.stdout.strip()


def test_there_are_examples():
    assert len(EXAMPLES) >= 5
