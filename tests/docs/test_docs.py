"""The documentation site builds without warnings and carries the user guide made from the notebooks."""

from pathlib import Path

import pytest

sphinx_cmd = pytest.importorskip("sphinx.cmd.build")
DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_site_builds_with_the_user_guide(tmp_path):
    status = sphinx_cmd.build_main(["-W", "--keep-going", "-q", "-b", "html", "-d", str(tmp_path / "doctrees"),
                                    str(DOCS), str(tmp_path / "html")])
    assert status == 0
    html = tmp_path / "html"
    for page in ("getting-started", "user-guide", "conventions", "verification", "api"):
        assert (html / f"{page}.html").exists(), page
    notebooks = sorted(p.stem for p in (DOCS / "notebooks").glob("*.ipynb"))
    assert notebooks and all((html / "notebooks" / f"{name}.html").exists() for name in notebooks)
    assert "cross-check of the" in (html / "notebooks" / "02-hinf-two-ways.html").read_text(encoding="utf-8")
    assert (html / "generated" / "lmirobust.synthesis.html").exists()      # module notes docstrings refer to
    for name in ("01-norms-two-ways", "02-hinf-two-ways", "03-loop-shaping", "08-real-parameters"):
        page = (html / "notebooks" / f"{name}.html").read_text(encoding="utf-8")
        # dollar math is parsed into math nodes that MathJax renders, not shown as raw LaTeX
        assert "$$" not in page and "$\\gamma" not in page and 'class="math' in page, name
