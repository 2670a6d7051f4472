"""The README's Python snippets run as printed (issue 14 item 1), in one namespace, top to bottom."""

import pathlib
import re

import lmirobust as lr

README = pathlib.Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 2
    namespace = {}
    for code in blocks:
        exec(compile(code, str(README), "exec"), namespace)
    assert namespace["res"].verification.passed
