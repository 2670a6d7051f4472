"""Lazy public names for a package (PEP 562): each imported from its module on first use.

``import lmirobust`` and ``lmirobust --help`` then cost a few milliseconds instead of the seconds that
python-control, cvxpy and scipy take to import; a name's module is imported when the name is first used.
(SciPy and scikit-image do the same with the ``lazy_loader`` package; four lines of it are not worth a
dependency.)
"""

from __future__ import annotations

import importlib
import importlib.util


def exports(package: str, sources: dict):
    """``(__getattr__, __dir__)`` for ``package`` whose public ``name`` lives in module ``sources[name]``
    (relative, ``".analysis"``); other attributes that name a subpackage or module import it."""
    namespace = importlib.import_module(package).__dict__

    def __getattr__(name):
        module = sources.get(name)
        if module is not None:
            value = getattr(importlib.import_module(module, package), name)
            namespace[name] = value
            return value
        if not name.startswith("__") and importlib.util.find_spec(f"{package}.{name}") is not None:
            return importlib.import_module(f".{name}", package)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(namespace) | set(sources))

    return __getattr__, __dir__
