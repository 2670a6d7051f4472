"""Progress bars for long iterations: shown by default when someone is watching.

``progress=None`` (the default of every long operation) is tqdm's own "auto" idea made
explicit: a bar on an interactive terminal (``sys.stderr.isatty()``) or in a Jupyter
kernel with ipywidgets (the widget bar of ``tqdm.notebook``), none in pipes, logs and CI.
Without ipywidgets a notebook gets no automatic bar: the text bar would store one output
per update in the notebook, and ``tqdm.auto`` would warn about the missing widgets.
``True``/``False`` force it; the environment variable ``LMIROBUST_PROGRESS`` (``0`` or
``1``) overrides the automatic choice for a whole session.
The bars themselves are tqdm's; only the choice of when to show them is written here.
"""

from __future__ import annotations

import importlib.util
import os
import sys

__all__ = ["progress_enabled", "progress_bar"]


def _in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    try:
        ip = shell.get_ipython()
    except AttributeError:
        return False
    return ip is not None and "IPKernelApp" in getattr(ip, "config", {})


def progress_enabled(progress) -> bool:
    """Whether to draw a bar: ``progress`` if it is a bool, else the automatic choice of the module notes."""
    if progress is not None:
        return bool(progress)
    forced = os.environ.get("LMIROBUST_PROGRESS")
    if forced in ("0", "1"):
        return forced == "1"
    stream = sys.stderr
    if bool(getattr(stream, "isatty", lambda: False)()):
        return True
    # in a notebook only the widget bar: a text bar would store one output per update in the notebook
    return _in_notebook() and importlib.util.find_spec("ipywidgets") is not None


def progress_bar(progress, **options):
    """A tqdm bar (disabled, so a cheap no-op, when :func:`progress_enabled` says no).

    ``options`` go to tqdm (``total``, ``desc``, ``unit``, ``leave``, an ``iterable``).
    """
    enabled = progress_enabled(progress)
    if enabled and _in_notebook() and importlib.util.find_spec("ipywidgets") is not None:
        from tqdm.notebook import tqdm
    else:
        from tqdm import tqdm
    return tqdm(disable=not enabled, **options)
