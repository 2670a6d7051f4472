"""The console script: help, demo table, plots."""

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
    # norms and μ bounds agree to 1e-6; a synthesis optimum by the LMI route stands up to 1e-5 above the
    # Riccati one (two SDPs, the second capped: lmi/hinf.py; measured 1.8e-6 on the mixsyn row, whose
    # weight has a pole at z = 1 − 1e-5)
    for r in rows:
        assert r.rel_gap < (1e-5 if r.quantity in ("optimal γ", "H2 cost") else 1e-6), r


def test_demo_command_writes_plots(tmp_path, capsys, monkeypatch):
    """``lmirobust demo --plots DIR``: the table, the plots, the width.

    The later sections (reduction, D-K, real parameters, the jet engine: about 1.5 min together) are
    replaced by one line here; CI runs the whole demo as the README's first command and each section
    has its own tests (test_reduction, test_musyn, test_uncertain, test_control_diagnostics).
    """
    import lmirobust.demo as demo

    for section in ("reduction_rows", "dk_rows", "real_parameter_rows", "control_diagnostic_rows"):
        monkeypatch.setattr(demo, section, lambda *args, **kwargs: ["(section skipped in this test)"])
    assert main(["demo", "--plots", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "0 failed verification" in out and "IFAC 1993" in out
    # the default --width; "wrote <path>" lines carry the (unwrappable) temporary path
    long_lines = [line for line in out.splitlines() if len(line) > 100 and not line.startswith("wrote ")]
    assert not long_lines, long_lines
    pngs = sorted(tmp_path.glob("*.png"))
    assert len(pngs) >= 4 and all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    assert (tmp_path / "sigma-ifac-1993-4-1-zoh.png") in pngs                # named after the plant


def test_long_steps_are_announced_when_someone_is_watching(capsys, monkeypatch):
    """Before each long section the demo says on stderr what is running (a terminal, or LMIROBUST_PROGRESS=1);
    in a pipe it is silent there (the other tests)."""
    import lmirobust.demo as demo

    for section in ("run_demo", "reduction_rows", "dk_rows", "real_parameter_rows", "control_diagnostic_rows"):
        monkeypatch.setattr(demo, section, lambda *args, **kwargs: [])
    monkeypatch.setattr(demo, "demo_plants", lambda: {})
    monkeypatch.setenv("LMIROBUST_PROGRESS", "1")
    assert main(["demo"]) == 0
    err = capsys.readouterr().err
    assert "... D-K iteration" in err and "... the robust-stability margin" in err and "... norms" in err
    monkeypatch.setenv("LMIROBUST_PROGRESS", "0")
    main(["demo"])
    assert capsys.readouterr().err == ""


def test_demo_table_fits_the_width_asked_for():
    from lmirobust.demo import DemoRow, format_table

    rows = [DemoRow("a plant with a long descriptive name", "H∞ norm", 1.5, 1.5000001, 6.7e-8, True, 1e-3, 2e-2)]
    for width in (90, 100, 140):
        lines = format_table(rows, width).splitlines()
        assert max(len(line) for line in lines) <= width
    assert "a plant with a long descriptive name" in format_table(rows, 140)


# --- errors: refused before any work, one line on stderr, exit status 2 -----------------------------------

def test_bad_counts_are_refused_in_one_line_before_any_work(capsys):
    import pytest

    for argv in (["ifac93", "--table", "1", "--runs", "-3"], ["jetengine", "--order", "0"], ["demo", "--width", "5"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
        out = capsys.readouterr()
        assert out.out == "" and len(out.err.strip().splitlines()) == 1 and "error: argument" in out.err


def test_a_library_error_is_one_line_with_exit_status_2(capsys, monkeypatch):
    import lmirobust.casestudies.jet_engine.study as study
    from lmirobust.exceptions import AssumptionError

    def fails(*args, **kwargs):
        raise AssumptionError("the reduced controller does not stabilize the engine\nsecond line")

    monkeypatch.setattr(study, "run_study", fails)
    assert main(["jetengine"]) == 2
    err = capsys.readouterr().err
    assert err == "lmirobust jetengine: error: the reduced controller does not stabilize the engine\n"


def test_study_reports_fit_100_columns(capsys):
    """The tables and prose of ``ifac93`` and ``glasstube`` at most 100 characters a line (they reached 139
    and 209), violated bounds told apart from their bound, rise bounds in their natural form."""
    from lmirobust.casestudies.glasstube.study import _violation

    assert main(["ifac93", "--stress", "1", "--method", "pi", "--runs", "2"]) == 0
    assert main(["glasstube"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) <= 100, max(lines, key=len)
    assert any("box margin" in line for line in lines)                         # the margin column has a header
    assert _violation("od_overshoot", 1.0004, 1.0) == "od_overshoot 1.0004 > 1"
    assert _violation("wt_rise", -0.1757, -0.18) == "wt_rise: min y 0.1757 < 0.18"
