"""Every example script runs as printed, without a warning the reader did not cause (issue 14 items 1–2)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.py"))
#: Examples whose computation a notebook the tests execute repeats call for call (run with ``-m slow``):
#: mu_distillation.py is notebook 04's H∞ design, μ analysis and 4 D-K steps at T = 0.1 min (39 s);
#: glasstube_study.py is ``run_study(1, 1, identify=True)``, whose identification and study notebook 10 and
#: test_glasstube_study run (21 s).
REPEATED_BY_A_NOTEBOOK = {"mu_distillation.py", "glasstube_study.py"}


def _marked(path):
    return pytest.param(path, marks=pytest.mark.slow) if path.name in REPEATED_BY_A_NOTEBOOK else path


@pytest.mark.parametrize("path", [_marked(p) for p in EXAMPLES], ids=[p.name for p in EXAMPLES])
def test_example_runs_quietly(path):
    out = subprocess.run([sys.executable, "-W", "error::lmirobust.exceptions.LmiRobustWarning", str(path)],
                         capture_output=True, text=True, timeout=600, cwd=path.parent,
                         env={**os.environ, "MPLBACKEND": "Agg", "LMIROBUST_PROGRESS": "0"})
    assert out.returncode == 0, out.stderr[-2000:]
    assert "Warning" not in out.stderr, out.stderr[-2000:]
    assert out.stdout.strip()


def test_there_are_examples():
    assert len(EXAMPLES) >= 5
