"""The console script: help, demo table, plots."""

import subprocess
import sys

from lmirobust.cli import main
from lmirobust.demo import run_demo


def test_help_lists_demo(capsys):
    try:
        main(["--help"])
    except SystemExit as exit_:
        assert exit_.code == 0
    assert "demo" in capsys.readouterr().out


def test_demo_rows_all_verify():
    rows = run_demo()
    assert len(rows) >= 8 and all(r.verified for r in rows)
    assert all(r.rel_gap < 1e-6 for r in rows)


def test_demo_command_writes_plots(tmp_path):
    out = subprocess.run([sys.executable, "-m", "lmirobust.cli", "demo", "--plots", str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "0 failed verification" in out.stdout and "IFAC 1993" in out.stdout
    assert max(len(line) for line in out.stdout.splitlines()) <= 100      # the default --width
    pngs = sorted(tmp_path.glob("*.png"))
    assert len(pngs) >= 4 and all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    assert (tmp_path / "sigma-ifac-1993-4-1-zoh.png") in pngs                # named after the plant


def test_demo_table_fits_the_width_asked_for():
    from lmirobust.demo import DemoRow, format_table

    rows = [DemoRow("a plant with a long descriptive name", "H∞ norm", 1.5, 1.5000001, 6.7e-8, True, 1e-3, 2e-2)]
    for width in (90, 100, 140):
        lines = format_table(rows, width).splitlines()
        assert max(len(line) for line in lines) <= width
    assert "a plant with a long descriptive name" in format_table(rows, 140)
