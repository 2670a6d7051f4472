"""Uncertain real parameters, LFT models of parameter boxes, and robust analysis over them.

* :mod:`lmirobust.uncertain.lft` — :class:`ureal`, :class:`UncertainMatrix` (LFT algebra), :func:`affine`;
* :mod:`lmirobust.uncertain.system` — :func:`uss`, :class:`UncertainSystem` (bilinear discretisation, sampling,
  closing a controller);
* :mod:`lmirobust.uncertain.robust` — the robust-stability margin over the parameter box.
"""

from .lft import UncertainMatrix, affine, block, ureal
from .system import UncertainSystem, close_delta, uss

__all__ = ["ureal", "UncertainMatrix", "affine", "block", "uss", "UncertainSystem", "close_delta"]
