"""The README's Python snippets run as printed (issue 14 item 1), in one namespace, top to bottom."""

import pathlib
import re

import lmirobust as lr

README = pathlib.Path(__file__).resolve().parent.parent.parent / "README.md"


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 2
    namespace = {}
    for code in blocks:
        exec(compile(code, str(README), "exec"), namespace)
    assert namespace["res"].verification.passed


DOCS = README.parent / "docs"


def _rst_python_blocks(text: str) -> list[str]:
    """The bodies of ``.. code-block:: python`` directives (indented lines after a blank line)."""
    blocks = []
    for match in re.finditer(r"^\.\. code-block:: python\n\n((?:(?:    .*)?\n)+)", text, flags=re.M):
        lines = match.group(1).splitlines()
        blocks.append("\n".join(line[4:] for line in lines))
    return blocks


def test_documentation_python_blocks_run():
    pages = sorted(DOCS.glob("*.rst"))
    ran = 0
    for page in pages:
        namespace = {}
        for code in _rst_python_blocks(page.read_text(encoding="utf-8")):
            exec(compile(code, str(page), "exec"), namespace)
            ran += 1
    assert ran >= 1
