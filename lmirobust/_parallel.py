"""Executor plumbing: what crosses a process boundary, and which failures of a trial are not crashes.

Work sent through a ``concurrent.futures.Executor`` (a process pool, a Dask client's executor) must
pickle; python-control's ``StateSpace`` holds a lambda and does not, so systems travel as plain arrays
(:func:`portable`, :func:`from_portable`).  Frozen dataclasses (a design, a record) travel with each
system field converted, so the callers need not know which fields hold systems.
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np

from .exceptions import LmiRobustError

__all__ = ["REJECTED", "portable", "from_portable"]

#: Exceptions of a design step that make a trial *rejected* (never a crash of a search or a sweep).
REJECTED = (LmiRobustError, np.linalg.LinAlgError, ArithmeticError, ValueError)

_TAG = "ss"


def portable(item):
    """``item`` with every system as plain arrays ``("ss", A, B, C, D, dt)``, for a process pool.

    A system (``StateSpace`` or ``TransferFunction``) becomes the tuple; a dataclass instance is copied
    with its system fields converted; anything else is returned as it is.
    """
    if isinstance(item, (control.StateSpace, control.TransferFunction)):
        S = control.ss(item)
        return (_TAG, *(np.asarray(M, float) for M in (S.A, S.B, S.C, S.D)), S.dt)
    if dataclasses.is_dataclass(item) and not isinstance(item, type):
        return dataclasses.replace(item, **{f.name: portable(getattr(item, f.name))
                                            for f in dataclasses.fields(item) if f.init})
    return item


def from_portable(item):
    """The inverse of :func:`portable` (anything else is returned as it is)."""
    if isinstance(item, tuple) and item and item[0] == _TAG:
        return control.StateSpace(*item[1:])
    if dataclasses.is_dataclass(item) and not isinstance(item, type):
        return dataclasses.replace(item, **{f.name: from_portable(getattr(item, f.name))
                                            for f in dataclasses.fields(item) if f.init})
    return item
