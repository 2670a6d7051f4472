"""A plain install (no extras, so no slycot) runs the demo and builds MIMO plants from transfer functions."""

import subprocess
import sys

BLOCK_SLYCOT = "import sys; sys.modules['slycot'] = None\n"      # ``import slycot`` now raises ImportError


def _run(code):
    out = subprocess.run([sys.executable, "-c", BLOCK_SLYCOT + code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


def test_mimo_transfer_functions_without_slycot():
    out = _run("import control, lmirobust as lr\n"
               "Gc = control.tf([[[1.0], [0.5]], [[0.2], [1.0]]], [[[1, 1], [1, 2]], [[1, 1.5], [1, 0.8]]])\n"
               "print(lr.c2d(Gc, 0.1, 'zoh').nstates, lr.tf2ss(Gc).nstates)\n")
    assert out.split() == ["4", "4"]


def test_the_demo_runs_without_slycot():
    """The README's first command on a wheel without extras (the whole demo, about 40 s)."""
    out = _run("from lmirobust.cli import main\nraise SystemExit(main(['demo']))\n")
    assert "0 failed verification" in out and "distillation" in out
